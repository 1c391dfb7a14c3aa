#include "fixes/fix_hybrid_coupling.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <unordered_map>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "fix_gravity.h"
#include "fix_particledistribution_discrete.h"
#include "fix_template_sphere.h"
#include "fix_mesh_surface.h"
#include "fix_property_global.h"
#include "fix_wall_gran.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "output.h"
#include "primitive_wall.h"
#include "random_park.h"
#include "region.h"
#include "multi_vector_container.h"
#include "tri_mesh.h"
#include "update.h"

#include "deck_args.h"
#include "fixes/fix_mpm_material.h"
#include "mpm/errors.h"
#include "mpm/packing.h"

using namespace LAMMPS_NS;
using namespace LAMMPS_NS::FixConst;

namespace liggghts_hybrid {

namespace {

// Every rank's `local` doubles, concatenated in rank order: on every rank (to_all) or on rank 0 only
// (the other ranks get an empty vector). For geometry and restart records, never per step.
std::vector<double> gather_doubles(MPI_Comm comm, const std::vector<double> &local, bool to_all) {
  int me = 0, nprocs = 1;
  MPI_Comm_rank(comm, &me);
  MPI_Comm_size(comm, &nprocs);
  const int n = static_cast<int>(local.size());
  std::vector<int> counts(nprocs, 0), offsets(nprocs, 0);
  if (to_all)
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  else
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  for (int r = 1; r < nprocs; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<double> all;
  if (to_all || me == 0) all.resize(static_cast<std::size_t>(offsets.back() + counts.back()));
  if (to_all)
    MPI_Allgatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm);
  else
    MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, comm);
  return all;
}

// Reads Neighbor's protected type-exclusion list (`neigh_modify exclude type I J`) without an instance:
// a pointer-to-member formed through a derived class applies to the base object.
// The number fractions of a particle distribution's templates are protected; read them the same way.
struct DistributionWeights : FixParticledistributionDiscrete {
  static double *of(FixParticledistributionDiscrete *f) { return f->*(&DistributionWeights::distweight); }
};

struct NeighborExclusions : Neighbor {
  static int count(Neighbor *n) { return n->*(&NeighborExclusions::nex_type); }
  static int *first(Neighbor *n) { return n->*(&NeighborExclusions::ex1_type); }
  static int *second(Neighbor *n) { return n->*(&NeighborExclusions::ex2_type); }
};

// FixGravity's protected varflag: CONSTANT (0) unless a component is given by a variable.
struct GravityState : FixGravity {
  static bool varies(FixGravity *g) { return g->*(&GravityState::varflag) != 0; }
};

using Clock = std::chrono::steady_clock;
// The tangential velocity of a wall/gran primitive with keyword 'shear' (FixWallGran's protected
// shearDim_ and vshear_), reached by the explicit-instantiation access idiom of modify_access.h.
template <class Tag, typename Tag::type Member>
struct WallMemberAccess {
  friend typename Tag::type wall_member(Tag) { return Member; }
};
struct WallShearDim {
  using type = int FixWallGran::*;
  friend type wall_member(WallShearDim);
};
struct WallShearSpeed {
  using type = double FixWallGran::*;
  friend type wall_member(WallShearSpeed);
};
template struct WallMemberAccess<WallShearDim, &FixWallGran::shearDim_>;
template struct WallMemberAccess<WallShearSpeed, &FixWallGran::vshear_>;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using CellKey = FixHybridCoupling::CellKey;
struct CellHash {
  std::size_t operator()(const CellKey &c) const { return mpm::CellIndexHash()(mpm::CellIndex{c.i, c.j, c.k}); }
};

CellKey cell_of(const double *x, const double *origin, double h) {
  return CellKey{static_cast<long>(std::floor((x[0] - origin[0]) / h)),
                 static_cast<long>(std::floor((x[1] - origin[1]) / h)),
                 static_cast<long>(std::floor((x[2] - origin[2]) / h))};
}

// What the grains of one cell hand to the continuum in a conversion.
struct CellBin {
  double mass = 0.0;
  double momentum[3] = {0, 0, 0};
  double stress_volume[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // share of the grains' stress x volume [Pa m^3]
  double first_moment[3] = {0, 0, 0};  // sum of given mass x position: where the material is
  double share = 1.0;  // continuum share of the cell's material: 1 - w in a hybrid cell, 1 in a continuum one
};

}  // namespace

FixHybridCoupling::FixHybridCoupling(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  parse(narg, arg);
  vector_flag = 1;
  size_vector = kVectorSize;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;
  force_reneighbor = 1;
  next_reneighbor = -1;
  peratom_flag = 1;
  size_peratom_cols = 2;
  peratom_freq = 1;
  state_ = nullptr;
  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
  for (int i = 0; i < atom->nlocal; ++i) set_arrays(i);

  // Per-atom contact stress (contacts only, no kinetic part), read when grains become material points.
  stress_id_ = std::string(id) + "_contact_stress";
  std::string group_name = "all";
  const char *cargs[] = {stress_id_.c_str(), group_name.c_str(), "stress/atom", "pair"};
  modify->add_compute(4, const_cast<char **>(cargs));
}

FixHybridCoupling::~FixHybridCoupling() {
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(state_);
  memory->destroy(zone_);
  if (modify->find_compute(stress_id_.c_str()) >= 0) modify->delete_compute(stress_id_.c_str());
}

std::string FixHybridCoupling::who() const { return std::string("fix ") + id + " hybrid/coupling"; }

void FixHybridCoupling::parse(int narg, char **arg) {
  DeckArgs a(lmp, who(), narg, arg, 3);
  bool have_cell = false, train_tolerance_given = false, flip_given = false;
  std::vector<std::string> oracle_keywords, shear_keywords;  // the latter mean something only with oracle 2
  // the oracle's positive parameters: lengths, the shear threshold and its rate floor
  const std::map<std::string, double *> oracle_lengths = {
      {"depth", &oracle_params_.depth},           {"half_thickness", &oracle_params_.half_thickness},
      {"window", &oracle_params_.window},         {"shear", &oracle_params_.shear_threshold},
      {"shear_floor", &oracle_params_.rate_floor}, {"shear_length", &oracle_params_.grain_length}};
  twin_of_.assign(atom->ntypes + 1, 0);
  base_of_.assign(atom->ntypes + 1, 0);
  const int ntypes = atom->ntypes;
  while (!a.done()) {
    const std::string kw = a.keyword();
    if (kw == "material") {
      material_id_ = a.word(kw);
    } else if (kw == "cell") {
      solver_params_.h = a.real(kw, 0, 1e30, true);
      have_cell = true;
    } else if (kw == "ppc") {
      ppc_ = a.integer(kw, 1, 8);
    } else if (kw == "kernel") {
      solver_params_.kernel = a.choice(kw, "quadratic|linear") == 0 ? mpm::KernelType::QuadraticBSpline
                                                                     : mpm::KernelType::Linear;
    } else if (kw == "transfer") {
      solver_params_.transfer = a.choice(kw, "apic|picflip") == 0 ? mpm::TransferScheme::APIC
                                                                   : mpm::TransferScheme::PicFlip;
    } else if (kw == "flip") {
      solver_params_.flip_fraction = a.real(kw, 0, 1);
      flip_given = true;
    } else if (kw == "advect") {
      solver_params_.advect_with_grid_velocity = a.choice(kw, "points|grid") == 1;
    } else if (kw == "point_type") {
      point_type_ = a.integer(kw, 1, ntypes);
    } else if (kw == "twin") {
      const int base = a.integer(kw, 1, ntypes), twin = a.integer(kw, 1, ntypes);
      if (base == twin) a.fail("keyword 'twin' value '" + std::to_string(twin) + "': a type cannot be its own twin");
      if (twin_of_[base] || base_of_[base] || twin_of_[twin] || base_of_[twin])
        a.fail("keyword 'twin' value '" + std::to_string(base) + " " + std::to_string(twin) +
               "': each type may appear in one twin pair only");
      twin_of_[base] = twin;
      base_of_[twin] = base;
    } else if (kw == "hybrid_weight") {
      hybrid_weight_ = a.real(kw, 0, 1, true, true);
    } else if (kw == "origin") {
      for (int d = 0; d < 3; ++d) solver_params_.origin[d] = a.real(kw, -1e30, 1e30);
      origin_given_ = true;
    } else if (kw == "pin") {
      Pin p;
      p.region_id = a.word(kw);
      if (domain->find_region(const_cast<char *>(p.region_id.c_str())) < 0)
        a.fail("keyword 'pin' value '" + p.region_id + "' is not a region id");
      p.label = static_cast<Label>(a.choice(kw, "discrete|hybrid|continuum"));
      pins_.push_back(p);
    } else if (kw == "sticky") {
      sticky_walls_.push_back(a.word(kw));
    } else if (kw == "wall_friction") {
      const std::string wid = a.word(kw);
      const double mu = a.real(kw, 0, 1e30);
      for (const auto &given : wall_friction_)
        if (given.first == wid) a.fail("keyword 'wall_friction' value '" + wid + "' is given twice");
      wall_friction_.emplace_back(wid, mu);
    } else if (kw == "convert_at_start") {
      convert_at_start_ = a.yes_no(kw);
    } else if (kw == "every") {
      every_ = a.integer(kw, 0, 1000000000);
      // the contact stress is tallied on the step before a conversion, scheduled at the one before that
      if (every_ == 1) a.fail("keyword 'every' value '1' is below 2 (0 = convert only at the start)");
    } else if (kw == "distribution") {
      distribution_id_ = a.word(kw);
    } else if (kw == "overlap") {
      overlap_ = a.real(kw, 0, 0.5);
    } else if (kw == "attempts") {
      attempts_ = a.integer(kw, 1, 100000);
    } else if (kw == "placement") {
      relaxed_placement_ = a.choice(kw, "relax|darts") == 0;
    } else if (kw == "seed") {
      seed_ = a.integer(kw, 10001, 2147483646);
      bool prime = true;
      for (int q = 2; static_cast<long>(q) * q <= seed_ && prime; ++q) prime = seed_ % q != 0;
      if (!prime) a.fail("keyword 'seed' value '" + std::to_string(seed_) + "' is not a prime (> 10000)");
    } else if (kw == "mpm_every") {
      mpm_every_ = a.integer(kw, 1, 1000);
    } else if (kw == "cfl") {
      solver_params_.cfl = a.real(kw, 0, 1, true);
    } else if (kw == "local_damping") {
      solver_params_.local_damping = a.real(kw, 0, 1, false, true);
    } else if (kw == "train_periods") {
      training_.max_periods = a.integer(kw, 0, 1000000);
    } else if (kw == "train_tolerance") {
      training_.tolerance = a.real(kw, 0, 1, true, false);
      train_tolerance_given = true;
    } else if (kw == "oracle") {
      oracle_on_ = a.choice(kw, "none|distance") == 1;
    } else if (kw == "packing") {
      oracle_params_.phi_threshold = a.real(kw, 0, 1, true, true);
      oracle_keywords.push_back(kw);
    } else if (kw == "refine") {
      oracle_params_.refine = a.integer(kw, 1, 8);
      oracle_keywords.push_back(kw);
    } else if (kw == "shear_release") {
      oracle_params_.shear_release = a.real(kw, 0, 1, true);
      oracle_keywords.push_back(kw);
      shear_keywords.push_back(kw);
    } else if (kw == "shear_persist") {
      oracle_params_.shear_persist = a.integer(kw, 1, 1000000);
      oracle_keywords.push_back(kw);
      shear_keywords.push_back(kw);
    } else if (kw == "shear_reach") {
      oracle_params_.shear_reach = a.real(kw, 0, 1e30, true);
      oracle_keywords.push_back(kw);
      shear_keywords.push_back(kw);
    } else if (kw == "walls") {
      oracle_params_.walls_discrete = a.choice(kw, "continuum|discrete") == 1;
      oracle_keywords.push_back(kw);
    } else if (oracle_lengths.count(kw)) {
      *oracle_lengths.at(kw) = a.real(kw, 0, 1e30, true);
      oracle_keywords.push_back(kw);
    } else {
      a.unknown(kw);
    }
  }
  if (material_id_.empty()) a.fail("keyword 'material' is required (the id of a fix mpm/material)");
  if (!have_cell) a.fail("keyword 'cell' is required (grid spacing, length units)");
  if (point_type_ == 0) a.fail("keyword 'point_type' is required (the atom type reserved for material points)");
  if (twin_of_[point_type_] || base_of_[point_type_])
    a.fail("keyword 'point_type' value '" + std::to_string(point_type_) + "' is also in a twin pair");
  bool any_twin = false;
  for (int t = 1; t <= ntypes; ++t) any_twin |= twin_of_[t] != 0;
  if (!any_twin) a.fail("keyword 'twin' is required: at least one 'twin BASE TWIN' pair of DEM types");
  if (!origin_given_)
    for (int d = 0; d < 3; ++d) solver_params_.origin[d] = domain->boxlo[d];
  if (flip_given && solver_params_.transfer != mpm::TransferScheme::PicFlip) {
    std::ostringstream value;
    value << solver_params_.flip_fraction;
    a.fail("keyword 'flip' value '" + value.str() + "': only with 'transfer picflip' (apic has no FLIP fraction)");
  }
  if (solver_params_.advect_with_grid_velocity && solver_params_.transfer != mpm::TransferScheme::PicFlip)
    a.fail("keyword 'advect' value 'grid': only with 'transfer picflip' (with apic the points already move with the grid's velocity)");
  try {
    solver_params_.validate();
  } catch (const mpm::ParameterError &e) {
    a.fail(e.what());
  }
  if (!oracle_on_ && !oracle_keywords.empty())
    a.fail("keyword '" + oracle_keywords.front() + "' needs 'oracle distance'");
  if (oracle_on_) {
    auto need = [&](double v, const char *kw, const char *what) {
      if (v == 0.0) a.fail(std::string("'oracle distance' needs keyword '") + kw + "' (" + what + ")");
    };
    need(oracle_params_.depth, "depth", "coupling depth L below the dilute surface, length units");
    need(oracle_params_.half_thickness, "half_thickness", "half thickness of the hybrid band, length units");
    need(oracle_params_.window, "window", "side of the packing-fraction window, about 2 grain diameters");
    if (!shear_keywords.empty() && oracle_params_.shear_threshold == 0.0)
      a.fail("keyword '" + shear_keywords.front() + "' needs keyword 'shear' above 0 (oracle 2 is off)");
    if (oracle_params_.shear_threshold > 0.0) {
      need(oracle_params_.rate_floor, "shear_floor", "smallest strain rate that counts, 1/time units");
      need(oracle_params_.grain_length, "shear_length", "grain diameter of the localization number");
    }
    oracle_params_.h = solver_params_.h;
    for (int d = 0; d < 3; ++d) oracle_params_.origin[d] = solver_params_.origin[d];
    try {
      oracle_params_.validate();
    } catch (const mpm::ParameterError &e) {
      a.fail(std::string("oracle: ") + e.what());
    }
  }
  try {
    training_.validate();
  } catch (const mpm::ParameterError &e) {
    a.fail(e.what());
  }
  if (train_tolerance_given && training_.max_periods == 0)
    a.fail("keyword 'train_tolerance' needs keyword 'train_periods' above 0 (stress training is off)");
  if (training_.max_periods > 0 && every_ == 0)
    a.fail("keyword 'train_periods' value '" + std::to_string(training_.max_periods) +
           "' needs keyword 'every' (cells are held for whole conversion periods)");
  if (every_ > 0 && distribution_id_.empty())
    a.fail("keyword 'every' value '" + std::to_string(every_) +
           "' needs keyword 'distribution' (the grains that points in discrete cells become)");
  if (!distribution_id_.empty() && seed_ == 0)
    a.fail("keyword 'distribution' value '" + distribution_id_ + "' needs keyword 'seed' (a prime > 10000)");
  if (seed_ > 0) random_.reset(new RanPark(lmp, std::to_string(seed_).c_str(), true));
  point_radius_ = 0.01 * solver_params_.h;
  conversion_pending_ = convert_at_start_;
}

int FixHybridCoupling::setmask() { return PRE_EXCHANGE | PRE_NEIGHBOR | END_OF_STEP; }

// ------------------------------------------------------------------------------------------------
// Set-up: every run re-reads the deck's walls, gravity and material, so a deck may change them
// between runs.

void FixHybridCoupling::init() {
  const int imat = modify->find_fix(material_id_.c_str());
  if (imat < 0) deck_error(lmp, who(), "keyword 'material' value '" + material_id_ + "' is not a fix id");
  material_ = dynamic_cast<FixMpmMaterial *>(modify->fix[imat]);
  if (!material_)
    deck_error(lmp, who(), "keyword 'material' value '" + material_id_ + "' is a fix of style '" +
                               modify->fix[imat]->style + "', not mpm/material");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->density_flag)
    deck_error(lmp, who(), "needs atom_style granular (per-atom radius, density and rmass)");
  for (Pin &p : pins_) {
    p.region = domain->find_region(const_cast<char *>(p.region_id.c_str()));
    if (p.region < 0) deck_error(lmp, who(), "keyword 'pin' value '" + p.region_id + "': the region no longer exists");
  }
  if (material_->params().inertial && solver_params_.transfer != mpm::TransferScheme::APIC)
    deck_error(lmp, who(), "keyword 'transfer' value 'picflip': material '" + material_id_ +
                               "' has keyword 'inertial', whose shear rate is the points' APIC velocity gradient (transfer apic)");
  check_host_configuration();
  read_gravity();
  read_distribution();

  mpm::SolverParams sp = solver_params_;
  sp.migration_margin = neighbor->skin;  // points move up to skin/2 between re-neighbour steps; margin doubled
  try {
    solver_ = std::make_unique<mpm::Solver>(sp, material_->params(), host_decomposition());
    coupling_ = std::make_unique<mpm::Coupling>(*solver_);
    coupling_->set_decomposition(host_decomposition());
  } catch (const mpm::ParameterError &e) {
    deck_error(lmp, who(), e.what());
  } catch (const mpm::DomainError &e) {
    cell_error(e);
  }
  if (oracle_on_ && !oracle_) {
    try {
      oracle_ = std::make_unique<mpm::ZoneOracle>(oracle_params_, host_decomposition());
    } catch (const mpm::DomainError &e) {
      cell_error(e);
    }
  }
  // Labels from a restart file carry the hysteresis into the first conversion after it.
  if (oracle_ && !restored_labels_.empty()) {
    oracle_->restore_labels(restored_labels_);
    oracle_->restore_flag_runs(restored_flag_runs_);
    restored_labels_.clear();
    restored_flag_runs_.clear();
  }

  stress_ = modify->find_compute_id(stress_id_.c_str());
  // The setup step's contact stress is needed when a conversion comes right after it.
  if (conversion_pending_ || (every_ > 0 && next_conversion_ - 1 == update->ntimestep))
    stress_->addstep(update->ntimestep);
}

void FixHybridCoupling::check_host_configuration() {
  const int ntypes = atom->ntypes;
  // Material points must be invisible to contacts: excluded from every pair with every type.
  std::vector<char> excluded(ntypes + 1, 0);
  const int nex = NeighborExclusions::count(neighbor);
  const int *e1 = NeighborExclusions::first(neighbor), *e2 = NeighborExclusions::second(neighbor);
  for (int k = 0; k < nex; ++k) {
    if (e1[k] == point_type_) excluded[e2[k]] = 1;
    if (e2[k] == point_type_) excluded[e1[k]] = 1;
  }
  for (int t = 1; t <= ntypes; ++t)
    if (!excluded[t])
      deck_error(lmp, who(), "keyword 'point_type' value '" + std::to_string(point_type_) +
                                 "': material points must not touch type " + std::to_string(t) +
                                 "; add 'neigh_modify exclude type " + std::to_string(point_type_) + " " +
                                 std::to_string(t) + "'");
  // Material points are moved by this fix only.
  for (int f = 0; f < modify->nfix; ++f) {
    Fix *fix = modify->fix[f];
    if (fix->time_integrate && fix->groupbit == 1)
      deck_error(lmp, who(), std::string("fix ") + fix->id + " (" + fix->style +
                                 ") integrates group all, which would move material points too; put it on the "
                                 "group of the grains");
    if (std::strncmp(fix->style, "wall/gran", 9) == 0) {
      FixWallGran *wall = static_cast<FixWallGran *>(fix);
      if (!wall->is_mesh_wall() && fix->groupbit == 1)
        deck_error(lmp, who(), std::string("fix ") + fix->id +
                                   " (wall/gran primitive) acts on group all, so material points would touch "
                                   "it; put it on the group of the grains");
      // A mesh wall's contacts follow its mesh/surface fix's group (the LIGGGHTS mesh-group bug).
      for (int m = 0; wall->is_mesh_wall() && m < wall->n_meshes(); ++m)
        if (wall->mesh_list()[m]->groupbit == 1)
          deck_error(lmp, who(), std::string("fix ") + wall->mesh_list()[m]->id + " (mesh/surface of wall fix " +
                                     fix->id + ") is on group all, so material points would touch the mesh; "
                                     "define it on the group of the grains");
    }
  }
  // the per-wall keywords name wall/gran fixes that still exist at this run
  auto require_wall = [&](const char *keyword, const std::string &wid) {
    const int f = modify->find_fix(wid.c_str());
    if (f < 0 || std::strncmp(modify->fix[f]->style, "wall/gran", 9) != 0)
      deck_error(lmp, who(), std::string("keyword '") + keyword + "' value '" + wid + "' is not the id of a wall/gran fix");
  };
  for (const std::string &wid : sticky_walls_) require_wall("sticky", wid);
  for (const auto &given : wall_friction_) {
    require_wall("wall_friction", given.first);
    if (std::find(sticky_walls_.begin(), sticky_walls_.end(), given.first) != sticky_walls_.end())
      deck_error(lmp, who(), "keyword 'wall_friction' value '" + given.first +
                                 "': the continuum sticks to this wall (keyword 'sticky'), so it has no friction");
  }
  // Exact third law between weights: a twin's Young's modulus is the hybrid weight times its base's,
  // with the same Poisson's ratio and the same per-pair coefficients (method.md section 2).
  const char *caller = style;
  FixPropertyGlobal *E = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("youngsModulus", "property/global", "peratomtype", ntypes, 0, caller));
  FixPropertyGlobal *nu = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("poissonsRatio", "property/global", "peratomtype", ntypes, 0, caller));
  for (int b = 1; b <= ntypes; ++b) {
    const int t = twin_of_[b];
    if (!t) continue;
    const double Eb = E->compute_vector(b - 1), Et = E->compute_vector(t - 1);
    if (std::abs(Et - hybrid_weight_ * Eb) > 1e-9 * Eb) {
      std::ostringstream m;
      m << "keyword 'twin' value '" << b << " " << t << "': youngsModulus of type " << t << " is " << Et
        << ", it must be hybrid_weight x that of type " << b << " = " << hybrid_weight_ * Eb;
      deck_error(lmp, who(), m.str());
    }
    if (nu->compute_vector(b - 1) != nu->compute_vector(t - 1))
      deck_error(lmp, who(), "keyword 'twin' value '" + std::to_string(b) + " " + std::to_string(t) +
                                 "': poissonsRatio of both types must be equal");
  }
  for (const char *name : {"coefficientRestitution", "coefficientFriction", "coefficientRollingFriction"}) {
    FixPropertyGlobal *c = static_cast<FixPropertyGlobal *>(
        modify->find_fix_property(name, "property/global", "peratomtypepair", ntypes, ntypes, caller, false));
    if (!c) continue;
    auto base = [&](int t) { return base_of_[t] ? base_of_[t] : t; };
    for (int i = 1; i <= ntypes; ++i)
      for (int j = 1; j <= ntypes; ++j)
        if (c->compute_array(i - 1, j - 1) != c->compute_array(base(i) - 1, base(j) - 1))
          deck_error(lmp, who(), std::string("keyword 'twin': ") + name + " of types " + std::to_string(i) + " " +
                                     std::to_string(j) + " differs from that of their base types " +
                                     std::to_string(base(i)) + " " + std::to_string(base(j)));
  }
}

void FixHybridCoupling::read_distribution() {
  templates_.clear();
  if (distribution_id_.empty()) return;
  const int f = modify->find_fix(distribution_id_.c_str());
  if (f < 0) deck_error(lmp, who(), "keyword 'distribution' value '" + distribution_id_ + "' is not a fix id");
  auto *pdd = dynamic_cast<FixParticledistributionDiscrete *>(modify->fix[f]);
  if (!pdd)
    deck_error(lmp, who(), "keyword 'distribution' value '" + distribution_id_ + "' is a fix of style '" +
                               modify->fix[f]->style + "', not particledistribution/discrete");
  const double *weights = DistributionWeights::of(pdd);
  double cumulative = 0.0;
  for (int k = 0; k < pdd->n_particletemplates(); ++k) {
    FixTemplateSphere *tp = pdd->get_template(k);
    const std::string tid = tp->id;
    if (tp->min_rad() != tp->max_rad())
      deck_error(lmp, who(), "keyword 'distribution' value '" + distribution_id_ + "': template " + tid +
                                 " has a radius distribution; enrichment needs constant-radius templates");
    const int type = tp->maxtype();
    if (type < 1 || type >= static_cast<int>(twin_of_.size()) || !twin_of_[type])
      deck_error(lmp, who(), "keyword 'distribution' value '" + distribution_id_ + "': template " + tid +
                                 " makes type " + std::to_string(type) + ", which has no 'twin'");
    cumulative += weights[k];
    templates_.push_back({type, tp->max_rad(), tp->massexpect() / tp->volexpect(), cumulative});
  }
  for (Template &t : templates_) t.cumulative /= cumulative;
}

// FixGravity's get_gravity() returns the vector its own init() sets. A gravity fix defined after this
// one (a deck that tilts gravity, as for a chute) has not run its init() when this fix's runs, and
// get_gravity() would return members never set: in practice the freed memory of the gravity fix it
// replaced, i.e. the old direction. Its init() only checks its variables and sets that vector, so it is
// run here first.
void FixHybridCoupling::read_gravity() {
  for (int d = 0; d < 3; ++d) solver_params_.gravity[d] = 0.0;
  for (int f = 0; f < modify->nfix; ++f) {
    if (std::strcmp(modify->fix[f]->style, "gravity") != 0) continue;
    FixGravity *gravity = static_cast<FixGravity *>(modify->fix[f]);
    gravity->init();
    if (GravityState::varies(gravity))
      deck_error(lmp, who(), std::string("fix ") + gravity->id +
                                 " (gravity) is given by variables; the continuum reads gravity once per run, so "
                                 "it must be constant (change it between runs instead)");
    double g[3];
    gravity->get_gravity(g);
    for (int d = 0; d < 3; ++d) solver_params_.gravity[d] += g[d];
  }
}

mpm::Decomposition FixHybridCoupling::host_decomposition() const {
  mpm::Decomposition dec;
  dec.comm = world;
  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  for (int d = 0; d < 3; ++d) {
    dec.sublo[d] = domain->sublo[d];
    dec.subhi[d] = domain->subhi[d];
    dec.boxlo[d] = domain->boxlo[d];
    dec.boxhi[d] = domain->boxhi[d];
    dec.periodic[d] = periodic[d] != 0;
    dec.at_lo[d] = comm->myloc[d] == 0;
    dec.at_hi[d] = comm->myloc[d] == comm->procgrid[d] - 1;
    // LIGGGHTS's procneigh wraps around even across non-periodic faces.
    dec.neighbor[d][0] = (dec.at_lo[d] && !dec.periodic[d]) ? MPI_PROC_NULL : comm->procneigh[d][0];
    dec.neighbor[d][1] = (dec.at_hi[d] && !dec.periodic[d]) ? MPI_PROC_NULL : comm->procneigh[d][1];
  }
  return dec;
}

// The deck's granular walls bound the continuum, with the deck's wall friction coefficient.
void FixHybridCoupling::build_walls() {
  solver_->clear_walls();
  moving_meshes_.clear();
  const int ntypes = atom->ntypes;
  FixPropertyGlobal *mu = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("coefficientFriction", "property/global", "peratomtypepair", ntypes, ntypes, style));
  int grain_type = 0;
  for (int t = 1; t <= ntypes && !grain_type; ++t)
    if (twin_of_[t]) grain_type = t;
  std::string wid;  // the wall/gran fix whose walls are being made
  auto make_wall = [&](std::shared_ptr<const mpm::WallGeometry> g, int wall_type,
                       const Eigen::Vector3d &velocity = Eigen::Vector3d::Zero(), bool moved_by_host = false) {
    mpm::Wall w;
    w.geometry = std::move(g);
    w.velocity = velocity;
    w.moved_by_host = moved_by_host;
    const bool sticky = std::find(sticky_walls_.begin(), sticky_walls_.end(), wid) != sticky_walls_.end();
    w.contact = sticky ? mpm::WallContact::Sticky : mpm::WallContact::Coulomb;
    w.friction = mu->compute_array(wall_type - 1, grain_type - 1);
    for (const auto &given : wall_friction_)
      if (given.first == wid) w.friction = given.second;
    solver_->add_wall(w);
  };
  auto soup_distance = [&](const std::vector<double> &triangles) {
    const double h = solver_params_.h;
    return std::make_shared<mpm::TriangleSoupDistance>(triangles, 0.5 * h, 3.0 * h);
  };
  // Which side of a surface holds the material: the side with more grains (one reduction per wall).
  auto side_with_grains = [&](const std::function<double(const double *)> &signed_side) {
    double count[2] = {0, 0}, all[2];
    for (int i = 0; i < atom->nlocal; ++i) count[signed_side(atom->x[i]) > 0 ? 0 : 1] += 1;
    MPI_Allreduce(count, all, 2, MPI_DOUBLE, MPI_SUM, world);
    return all[0] >= all[1] ? 1.0 : -1.0;
  };
  for (int f = 0; f < modify->nfix; ++f) {
    if (std::strncmp(modify->fix[f]->style, "wall/gran", 9) != 0) continue;
    FixWallGran *wall = static_cast<FixWallGran *>(modify->fix[f]);
    wid = modify->fix[f]->id;
    if (!wall->is_mesh_wall()) {
      PrimitiveWall *pw = wall->primitiveWall();
      if (pw->axis() >= 0) {
        if (wall->is_moving())
          deck_error(lmp, who(), "fix " + wid + ": a wall/gran cylinder with keyword 'shear' does not bound the "
                                 "continuum in this version");
        // A cylinder along axis a (its parameters are private): from a probe p far outside, the radial
        // distance rho and the gap g to the surface give R = rho - g, and the gap vector d (from p
        // towards the surface) reaches the axis when scaled by rho / g.
        const int a = pw->axis();
        double p[3], d[3] = {0, 0, 0}, dv[3];
        for (int k = 0; k < 3; ++k) p[k] = domain->boxhi[k] + 10.0 * (domain->boxhi[k] - domain->boxlo[k]) + 1.0;
        p[a] = 0.5 * (domain->boxlo[a] + domain->boxhi[a]);
        const double rho = pw->calcRadialDistance(p, dv);
        const double g = pw->resolveContact(p, 0.0, d);
        if (!(g > 0.0) || !(rho > g))
          deck_error(lmp, who(), "fix " + wid + ": cannot read the cylinder of this wall/gran primitive");
        const double R = rho - g;
        double c[3];
        for (int k = 0; k < 3; ++k) c[k] = p[k] + d[k] * rho / g;
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const double centre[2] = {c[std::min(u, v)], c[std::max(u, v)]};
        const double s = side_with_grains([&](const double *x) {
          const double du = x[u] - c[u], dvv = x[v] - c[v];
          return R - std::sqrt(du * du + dvv * dvv);
        });
        make_wall(std::make_shared<mpm::AxisCylinder>(a, centre, R, s > 0), wall->atom_type_wall());
        continue;
      }
      // A plane x_a = pos: resolveContact(p) returns pos - p[a] along a, zero elsewhere.
      double p0[3] = {0, 0, 0}, p1[3] = {1, 1, 1}, d0[3] = {0, 0, 0}, d1[3] = {0, 0, 0};
      pw->resolveContact(p0, 0.0, d0);
      pw->resolveContact(p1, 0.0, d1);
      int a = -1;
      double pos = 0.0;
      for (int d = 0; d < 3; ++d)
        if (d1[d] != 0.0) {
          a = d;
          pos = p1[d] + d1[d];
        }
      if (a < 0)
        for (int d = 0; d < 3; ++d)
          if (d0[d] != 0.0) {
            a = d;
            pos = d0[d];
          }
      if (a < 0) deck_error(lmp, who(), "fix " + wid + ": cannot read the plane of this wall/gran primitive");
      const double s = side_with_grains([&](const double *x) { return x[a] - pos; });
      Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
      point[a] = pos;
      normal[a] = s;
      // A plane with keyword 'shear' slides in its own plane: the continuum meets it in its frame.
      Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
      if (wall->is_moving()) {
        const int dim = wall->*wall_member(WallShearDim{});
        if (dim == a)
          deck_error(lmp, who(), "fix " + wid + ": keyword 'shear' along the plane's normal does not bound the "
                                 "continuum (the plane does not move)");
        velocity[dim] = wall->*wall_member(WallShearSpeed{});
      }
      make_wall(std::make_shared<mpm::HalfSpace>(point, normal), wall->atom_type_wall(), velocity);
    } else {
      // The fix's meshes at rest make one surface per wall type. A mesh's open rim lets material pass (an
      // orifice); where two meshes meet (a silo's wall on its floor) the edge is a rim of each alone, and
      // only their union knows that the corner is closed (each alone read the outside of the corner as
      // the material's side, and the oracle a free surface there).
      std::map<int, std::vector<double>> at_rest;
      for (int m = 0; m < wall->n_meshes(); ++m) {
        FixMeshSurface *mesh = wall->mesh_list()[m];
        TriMesh *tm = mesh->triMesh();
        if (tm->isRotating() || tm->isScaling())
          deck_error(lmp, who(), std::string("fix ") + mesh->id +
                                     ": a rotating or scaling mesh does not bound the continuum in this version "
                                     "(translating ones do: move/mesh linear, linear/variable, wiggle, viblin)");
        std::vector<double> local;
        for (int t = 0; t < tm->sizeLocal(); ++t)
          for (int j = 0; j < 3; ++j) {
            double x[3];
            tm->node(t, j, x);
            local.insert(local.end(), x, x + 3);
          }
        // The whole mesh on every rank: its size is the geometry's, not the particle count's.
        const std::vector<double> all = gather_doubles(world, local, true);
        if (!tm->isMoving()) {
          std::vector<double> &same_type = at_rest[mesh->atomTypeWall()];
          same_type.insert(same_type.end(), all.begin(), all.end());
          continue;
        }
        // A translating mesh: its distance field, sampled where it is now, follows its displacement.
        make_wall(soup_distance(all), mesh->atomTypeWall(), Eigen::Vector3d::Zero(), true);
        moving_meshes_.push_back(MovingMesh{solver_->walls().size() - 1, tm});
      }
      for (const auto &kv : at_rest) make_wall(soup_distance(kv.second), kv.first);
    }
  }
}

// LIGGGHTS has moved the meshes in this step's initial_integrate, by their node velocity (fix move/mesh
// sets it every step) times dt: the walls follow by the same amount. One reduction per moving mesh.
void FixHybridCoupling::follow_moving_meshes() {
  for (MovingMesh &mm : moving_meshes_) {
    double local[4] = {0, 0, 0, 0}, sum[4];
    auto *v = mm.mesh->prop().getElementProperty<MultiVectorContainer<double, 3, 3>>("v");
    if (v) {
      double ***vn = v->begin();
      for (int e = 0; e < mm.mesh->sizeLocal(); ++e)
        for (int j = 0; j < 3; ++j) {
          for (int d = 0; d < 3; ++d) local[d] += vn[e][j][d];
          local[3] += 1.0;
        }
    }
    MPI_Allreduce(local, sum, 4, MPI_DOUBLE, MPI_SUM, world);
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    if (sum[3] > 0)
      for (int d = 0; d < 3; ++d) velocity[d] = sum[d] / sum[3];
    mm.displacement += velocity * update->dt;
    solver_->move_wall(mm.wall, velocity, mm.displacement - velocity * solver_->time());
  }
}

void FixHybridCoupling::check_time_step() {
  collect_elements();
  try {
    mpm::ParticleViews p = point_views();
    solver_->check_time_step(mpm_every_ * update->dt, p);
  } catch (const mpm::TimeStepError &e) {
    std::ostringstream v;
    v << solver_params_.h;
    std::string what = e.what();
    if (mpm_every_ > 1)
      what = "keyword 'mpm_every' value '" + std::to_string(mpm_every_) + "' makes the continuum's step " +
             std::to_string(mpm_every_) + " x the timestep: " + what;
    deck_error(lmp, who(), what + " (keyword 'cell' value '" + v.str() + "', material '" + material_id_ +
                               "'): lower the timestep" + (mpm_every_ > 1 ? " or mpm_every" : "") +
                               ", or coarsen the cell");
  }
}

// The grid's checks of a subdomain are local (one rank's subdomain may be too thin for the ghost layer
// while another's is not), so the error stops the run from the rank that finds it.
void FixHybridCoupling::cell_error(const mpm::DomainError &e) {
  std::ostringstream v;
  v << solver_params_.h;
  deck_error_one(lmp, who(), "keyword 'cell' value '" + v.str() + "': " + e.what());
}

// fix_modify ID shear T: oracle 2's threshold from the next oracle update on, 0 = off. Only where the
// fix's own keywords set oracle 2 up (its rate floor and length are kept from them). The oracle holds
// the threshold; oracle_params_ only built it.
int FixHybridCoupling::modify_param(int narg, char **arg) {
  if (narg < 1 || std::string(arg[0]) != "shear") return 0;
  DeckArgs a(lmp, "fix_modify " + std::string(id), narg, arg, 0);
  const std::string kw = a.keyword();
  const double threshold = a.real(kw, 0, 1e30);
  if (!oracle_ || oracle_->params().rate_floor <= 0.0 || oracle_->params().grain_length <= 0.0)
    a.fail("keyword 'shear' value '" + std::string(arg[1]) +
           "' needs oracle 2 set up by the fix's own keywords (oracle distance ... shear T shear_floor F shear_length L)");
  try {
    oracle_->set_shear_threshold(threshold);
  } catch (const mpm::ParameterError &e) {
    a.fail(std::string("keyword 'shear': ") + e.what());
  }
  return 2;
}

void FixHybridCoupling::follow_decomposition() {
  try {
    solver_->set_decomposition(host_decomposition());
    coupling_->set_decomposition(host_decomposition());
    if (oracle_) oracle_->set_decomposition(host_decomposition());
  } catch (const mpm::DomainError &e) {
    cell_error(e);
  }
}

void FixHybridCoupling::setup(int) {
  atoms_may_change();
  // A continuum step left under way by an earlier run (each run finishes its last one) is finished on
  // the atoms as they are, before the grid follows the subdomains.
  if (substeps_ > 0) {
    collect_elements();
    finish_continuum_step();
  }
  follow_decomposition();
  // In setup, not init: LIGGGHTS distributes a mesh's triangles over the ranks in its own setup, so at
  // init of the first run after read_restart a mesh is not yet where the atoms are.
  build_walls();
  refresh_zone_output();
  check_time_step();
  // Group membership of each DEM type's grains (integrator, gravity, walls), for grains made later.
  std::vector<int> mask(atom->ntypes + 1, 0);
  for (int i = 0; i < atom->nlocal; ++i) {
    const int t = atom->type[i];
    const int base = base_of_[t] ? base_of_[t] : t;
    if (t != point_type_) mask[base] |= atom->mask[i];
  }
  grain_mask_.assign(atom->ntypes + 1, 0);
  MPI_Allreduce(mask.data(), grain_mask_.data(), atom->ntypes + 1, MPI_INT, MPI_BOR, world);
  for (const Template &t : templates_)
    if (!grain_mask_[t.type]) grain_mask_[t.type] = 1 | groupbit;
  if (conversion_pending_) {
    stash_contact_stress();
    next_conversion_ = update->ntimestep + 1;
    next_reneighbor = next_conversion_;
  } else if (every_ > 0 && next_conversion_ > update->ntimestep) {
    // a later run, or a run from a restart file, keeps the schedule of the earlier one
    next_reneighbor = next_conversion_;
    if (next_conversion_ - 1 == update->ntimestep)
      stash_contact_stress();
    else
      stress_->addstep(next_conversion_ - 1);
  } else if (every_ > 0) {
    schedule_next_conversion();
  } else {
    next_conversion_ = -1;
  }
}

void FixHybridCoupling::pre_neighbor() {
  atoms_may_change();
  // Shrink-wrapped boxes change the subdomains at re-neighbouring; the grid follows.
  follow_decomposition();
}

// Points of a cell held for stress training lose their elastic strain with a time constant of half a
// conversion period (exp(-2) of their stress is left after one period), so that their load passes
// gradually to the grains they move with.
void FixHybridCoupling::relax_held_points(int host_steps) {
  const double keep = std::exp(-2.0 * host_steps / std::max(every_, 1));
  std::unique_ptr<mpm::DruckerPrager> law;
  for (int i : point_index_) {
    double *st = state_[i];
    if (st[kHeld] <= 0.0) continue;
    if (!law) law.reset(new mpm::DruckerPrager(material_->params()));
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> F(st + kF), tau(st + kTau);
    const mpm::Mat3 Fr = mpm::relaxed_elastic_state(F, keep);
    F = Fr;
    tau = law->kirchhoff(Fr);
  }
}

// ------------------------------------------------------------------------------------------------
// The coupled step: LIGGGHTS has advanced the grains (velocity Verlet, contacts, walls, gravity) by
// the time end_of_step runs; the continuum advances here and the two are made to agree.

// With mpm_every K the continuum steps K host steps at a time (sub-cycling): the first host step
// scatters the points and every host step advances the grid with that force, applies the walls and
// couples the grains, so that grains and continuum agree at every step. The points gather the grid's
// velocity after the K-th, and earlier wherever LIGGGHTS needs them current: before output,
// before re-neighbouring (points migrate and are sorted then), before a conversion, at a run's end.
void FixHybridCoupling::end_of_step() {
  const Clock::time_point t0 = Clock::now();
  if (!elements_unchanged()) collect_elements();
  solver_->reset_wall_impulse();
  // walls move with the step's end time
  solver_->set_time(update->atime + (update->ntimestep - update->atimestep) * update->dt);
  try {
    const bool first_substep = substeps_ == 0;
    if (first_substep) mpm_particles_to_grid();
    follow_moving_meshes();
    mpm_grid_update_and_walls(first_substep);
    const Clock::time_point tc = Clock::now();
    couple_grains();
    coupling_seconds_ += seconds_since(tc);
    ++substeps_;
    if (continuum_step_due()) finish_continuum_step();
  } catch (const mpm::DomainError &e) {
    deck_error_one(lmp, who(), e.what());
  }
  for (int d = 0; d < 3; ++d) wall_force_[d] = -solver_->wall_impulse()[d] / update->dt;
  if (!zone_output_current_) refresh_zone_output();
  if (next_conversion_ > 0 && update->ntimestep == next_conversion_ - 1) stash_contact_stress();
  mpm_seconds_ += seconds_since(t0);
}

void FixHybridCoupling::collect_elements() {
  point_index_.clear();
  grain_index_.clear();
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (type[i] == point_type_)
      point_index_.push_back(i);
    else if (is_twin(type[i]))
      grain_index_.push_back(i);
  }
  candidate_.assign(grain_index_.size(), 1);
  coupled_.assign(grain_index_.size(), 0);
  elements_current_ = true;
  elements_neighbor_call_ = neighbor->lastcall;
  elements_nlocal_ = atom->nlocal;
}

bool FixHybridCoupling::elements_unchanged() const {
  return elements_current_ && neighbor->lastcall == elements_neighbor_call_ && atom->nlocal == elements_nlocal_;
}

mpm::ParticleViews FixHybridCoupling::point_views() {
  mpm::ParticleViews p;
  const int *map = point_index_.data();
  double *s = state_ ? state_[0] : nullptr;
  p.count = point_index_.size();
  p.x = mpm::Vec3View(atom->x[0], 3, map);
  p.v = mpm::Vec3View(atom->v[0], 3, map);
  p.mass = mpm::ScalarView(atom->rmass, 1, map);  // the continuum's share: weights are in rmass already
  p.volume0 = mpm::ScalarView(s + kVol0, kState, map);
  p.F = mpm::Mat3View(s + kF, kState, map);
  p.C = mpm::Mat3View(s + kC, kState, map);
  p.tau = mpm::Mat3View(s + kTau, kState, map);
  p.hardening = mpm::ScalarView(s + kQ, kState, map);
  p.volume_correction = mpm::ScalarView(s + kVc, kState, map);
  return p;
}

mpm::GrainViews FixHybridCoupling::grain_views() {
  mpm::GrainViews g;
  const int *map = grain_index_.data();
  g.count = grain_index_.size();
  g.x = mpm::Vec3View(atom->x[0], 3, map);
  g.v = mpm::Vec3View(atom->v[0], 3, map);
  g.mass = mpm::ScalarView(atom->rmass, 1, map);
  return g;
}

void FixHybridCoupling::mpm_particles_to_grid() {
  mpm::ParticleViews p = point_views();
  solver_->particles_to_grid(p);
  solver_->reverse_exchange();
}

// The ghost nodes' velocities are read by G2P only: they are copied on the first step of a continuum
// step (with the masses the coupling's coverage test reads) and before G2P.
void FixHybridCoupling::mpm_grid_update_and_walls(bool first_substep) {
  if (first_substep)
    solver_->grid_update(update->dt);
  else
    solver_->continue_grid_update(update->dt);
  solver_->apply_boundary_conditions();
  if (first_substep) solver_->forward_exchange();
}

void FixHybridCoupling::couple_grains() {
  mpm::GrainViews g = grain_views();
  const mpm::CouplingSummary s = coupling_->grains_to_grid(solver_->grid(), g, candidate_.data(), coupled_.data());
  // The exchanges are timed apart: besides the transfer they hold the wait for slower ranks, which on
  // the steps without P2G is where the DEM's own imbalance between ranks shows first.
  Clock::time_point tx = Clock::now();
  coupling_->reverse_exchange();
  coupling_exchange_seconds_ += seconds_since(tx);
  shared_nodes_last_ = coupling_->constrain(solver_->grid());
  solver_->apply_boundary_conditions();  // walls act on the common velocity (method.md section 3, stage 10)
  coupling_->adopt_velocity(solver_->grid());
  tx = Clock::now();
  coupling_->forward_exchange();
  coupling_exchange_seconds_ += seconds_since(tx);
  // LIGGGHTS integrates with velocity Verlet: a grain's displacement this step is dt (v^n + v^{n+1})/2.
  coupling_->grid_to_grains(g, 0.5 * update->dt);
  coupled_last_ = s.coupled_grains;
}

bool FixHybridCoupling::continuum_step_due() const {
  const bigint step = update->ntimestep;
  return substeps_ >= mpm_every_ || step == update->laststep || step == output->next ||
         (next_conversion_ > 0 && step == next_conversion_ - 1);
}

// The caller has the element lists current (end_of_step collects them; other hooks collect first).
void FixHybridCoupling::finish_continuum_step() {
  if (substeps_ == 0) return;
  mpm_grid_to_particles_and_advect(substeps_ * update->dt);
  if (training_.max_periods > 0) relax_held_points(substeps_);
  substeps_ = 0;
  continuum_steps_ += 1.0;
}

void FixHybridCoupling::mpm_grid_to_particles_and_advect(double step) {
  solver_->forward_exchange();
  mpm::ParticleViews p = point_views();
  solver_->grid_to_particles(p, step);
  solver_->return_mapping(p);
  solver_->advect(p, step);
}

// ------------------------------------------------------------------------------------------------
// Zones and conversions

// Pins override the oracle. A cell the oracle would make continuum next to a cell pinned discrete is
// hybrid instead, so that continuum and grains always meet in a hybrid band (the oracle's own labels
// are graded: distances of neighbouring cells differ by less than 2 half_thickness + a cell).
FixHybridCoupling::Label FixHybridCoupling::label_at(const double *x) const {
  const double h = solver_params_.h;
  const double *o = solver_params_.origin;
  const CellKey key = cell_of(x, o, h);
  auto cached = label_cache_.find(key);
  if (cached != label_cache_.end()) return cached->second;
  auto pinned = [&](long i, long j, long k, Label &out) {
    const double c[3] = {o[0] + (i + 0.5) * h, o[1] + (j + 0.5) * h, o[2] + (k + 0.5) * h};
    bool any = false;
    for (const Pin &p : pins_)
      if (domain->regions[p.region]->match(c[0], c[1], c[2])) {
        out = p.label;
        any = true;
      }
    return any;
  };
  Label label = kDiscrete;
  if (!pinned(key.i, key.j, key.k, label) && oracle_) {
    label = static_cast<Label>(oracle_->label(mpm::CellIndex{key.i, key.j, key.k}));
    for (long a = -1; a <= 1 && label == kContinuum; ++a)
      for (long b = -1; b <= 1 && label == kContinuum; ++b)
        for (long c = -1; c <= 1 && label == kContinuum; ++c) {
          Label nb = kHybrid;
          if ((a || b || c) && pinned(key.i + a, key.j + b, key.k + c, nb) && nb == kDiscrete) label = kHybrid;
        }
  }
  label_cache_.emplace(key, label);
  return label;
}

// The oracle reads every local grain (volume from its radius, mass in the discrete system) and point.
void FixHybridCoupling::run_oracle() {
  collect_elements();
  std::vector<int> grains;
  grain_volume_.clear();
  for (int i = 0; i < atom->nlocal; ++i) {
    const int t = atom->type[i];
    if (t == point_type_ || !(twin_of_[t] || base_of_[t])) continue;
    grains.push_back(i);
    const double r = atom->radius[i];
    grain_volume_.push_back(4.0 / 3.0 * M_PI * r * r * r);
  }
  mpm::OracleInput in;
  in.grains = grains.size();
  in.grain_x = mpm::Vec3View(atom->x[0], 3, grains.data());
  in.grain_v = mpm::Vec3View(atom->v[0], 3, grains.data());
  in.grain_mass = mpm::ScalarView(atom->rmass, 1, grains.data());
  in.grain_volume = mpm::ScalarView(grain_volume_.data());
  in.points = point_index_.size();
  in.point_x = mpm::Vec3View(atom->x[0], 3, point_index_.data());
  in.point_v = mpm::Vec3View(atom->v[0], 3, point_index_.data());
  in.point_mass = mpm::ScalarView(atom->rmass, 1, point_index_.data());
  std::function<double(const double *)> wall_distance;
  if (!solver_->walls().empty())
    wall_distance = [this](const double *x) {
      const Eigen::Vector3d p(x[0], x[1], x[2]);
      double nearest = 1e300;
      for (const mpm::Wall &wall : solver_->walls()) {
        Eigen::Vector3d normal;
        nearest = std::min(nearest, wall.distance(p, solver_->time(), normal));
      }
      return nearest;
    };
  try {
    oracle_->update(in, wall_distance);
  } catch (const mpm::DomainError &e) {
    deck_error_one(lmp, who(), e.what());
  }
  const std::array<long, 3> mine = oracle_->owned_counts();
  const double local[4] = {double(mine[0]), double(mine[1]), double(mine[2]), double(oracle_->owned_shear_promoted())};
  MPI_Allreduce(local, cells_by_label_, 4, MPI_DOUBLE, MPI_SUM, world);
}

double FixHybridCoupling::full_grain_mass(int i) const {
  const double r = atom->radius[i];
  return atom->density[i] * 4.0 / 3.0 * M_PI * r * r * r;
}

void FixHybridCoupling::pre_exchange() {
  // Points migrate and are re-sorted in this step's exchange: they leave with their continuum step done.
  if (substeps_ > 0) {
    const Clock::time_point t0 = Clock::now();
    try {
      collect_elements();  // other fixes' pre_exchange may have added or removed atoms since end_of_step
      finish_continuum_step();
    } catch (const mpm::DomainError &e) {
      deck_error_one(lmp, who(), e.what());
    }
    mpm_seconds_ += seconds_since(t0);
  }
  if (next_conversion_ < 0 || update->ntimestep != next_conversion_) return;
  const Clock::time_point t0 = Clock::now();
  if (oracle_) run_oracle();
  // The dart throws of each conversion draw from a stream seeded by the step (and rank), so that a run
  // from a restart file throws the same darts as the run that wrote it.
  if (random_) {
    double where[3] = {static_cast<double>(update->ntimestep), static_cast<double>(comm->me), 0.0};
    random_->reset(seed_, where);
  }
  convert_by_labels();
  conversion_seconds_ += seconds_since(t0);
  conversion_pending_ = false;
  schedule_next_conversion();
}

void FixHybridCoupling::schedule_next_conversion() {
  next_conversion_ = every_ > 0 ? update->ntimestep + every_ : -1;
  next_reneighbor = next_conversion_;
  // The contact stress is read at the end of the step before the conversion: tally it then.
  if (next_conversion_ > 0) stress_->addstep(next_conversion_ - 1);
}

// The contact stress of each grain, carried in its tau slots into the conversion of the next step
// (atoms may only be created and deleted in pre_exchange of a re-neighbour step).
void FixHybridCoupling::stash_contact_stress() {
  stress_->compute_peratom();
  double **s = stress_->array_atom;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (atom->type[i] == point_type_) continue;
    double *tau = state_[i] + kTau;
    // columns xx yy zz xy xz yz, in pressure x volume, negative in compression (Cauchy sign)
    tau[0] = s[i][0];
    tau[4] = s[i][1];
    tau[8] = s[i][2];
    tau[1] = tau[3] = s[i][3];
    tau[2] = tau[6] = s[i][4];
    tau[5] = tau[7] = s[i][5];
  }
}

namespace {

// What the material points of a discrete cell hand back to grains.
struct EnrichmentPool {
  double mass = 0.0;
  double momentum[3] = {0, 0, 0};
  std::vector<int> points;  // local points in the cell
  std::vector<int> twins;   // local hybrid grains in the cell, to be restored to full weight
  mpm::CellStressTally stress;  // for stress training: what the cell's grains and points carry
};

}  // namespace

// Re-partitions the material by the current cell labels, conserving mass and momentum per cell:
// - homogenization: grains in continuum cells hand all their mass, grains of full weight in hybrid cells
//   (1 - w) of it, to the material points of their cell (new ppc^3 points when the cell has none);
// - enrichment: the points of a discrete cell restore its hybrid grains to full weight, then become new
//   grains (darts, with `placement relax` relaxed into holes; radii from the deck's particle distribution,
//   overlap <= `overlap` d), with the points' mean velocity. What is less than the next grain's mass, or
//   finds no room, stays on as few of the cell's points as hold it without growing.
void FixHybridCoupling::convert_by_labels() {
  for (Pin &p : pins_) domain->regions[p.region]->prematch();
  label_cache_.clear();
  const double h = solver_params_.h, w = hybrid_weight_;
  const double *origin = solver_params_.origin;
  const double rho_c = material_->params().density;
  const int nlocal0 = atom->nlocal;
  std::vector<char> remove(nlocal0, 0);
  std::unordered_map<CellKey, CellBin, CellHash> bins;
  std::unordered_map<CellKey, std::vector<int>, CellHash> points_in_cell;
  std::unordered_map<CellKey, EnrichmentPool, CellHash> pools;
  std::unordered_map<CellKey, double, CellHash> hybrid_twin_mass;  // hybrid cells with points: twins' mass
  double homogenized = 0, points_created = 0, grains_created = 0, points_removed = 0, twins_restored = 0;

  for (int i = 0; i < nlocal0; ++i) {
    const int t = atom->type[i];
    const bool point = t == point_type_, grain = !point && (twin_of_[t] || base_of_[t]);
    if (!point && !grain) continue;
    const CellKey key = cell_of(atom->x[i], origin, h);
    const Label label = label_at(atom->x[i]);
    if (point) {
      if (label == kDiscrete) {
        EnrichmentPool &p = pools[key];
        p.mass += atom->rmass[i];
        for (int d = 0; d < 3; ++d) p.momentum[d] += atom->rmass[i] * atom->v[i][d];
        p.points.push_back(i);
        const double *tau = state_[i] + kTau;
        p.stress.point_trace += (tau[0] + tau[4] + tau[8]) * state_[i][kVol0];
        p.stress.point_mass += atom->rmass[i];
      } else {
        points_in_cell[key].push_back(i);
        state_[i][kShare] = label == kContinuum ? 1.0 : 1.0 - w;
        state_[i][kHeld] = 0.0;
        if (label == kHybrid) hybrid_twin_mass.emplace(key, 0.0);
      }
      continue;
    }
    if (label == kDiscrete) {
      if (base_of_[t]) pools[key].twins.push_back(i);
      if (training_.max_periods > 0) {
        EnrichmentPool &p = pools[key];
        const double *tau = state_[i] + kTau;
        p.stress.grain_trace += tau[0] + tau[4] + tau[8];
        p.stress.grain_mass += atom->rmass[i];
      }
      continue;
    }
    if (label == kHybrid) hybrid_twin_mass[key] += base_of_[t] ? atom->rmass[i] : w * full_grain_mass(i);
    if (label == kHybrid && base_of_[t]) continue;  // already hybrid
    const double full = full_grain_mass(i);
    const double current = atom->rmass[i];
    const double keep = label == kContinuum ? 0.0 : w * full;
    const double give = current - keep;
    CellBin &b = bins[key];
    b.share = label == kContinuum ? 1.0 : 1.0 - w;
    b.mass += give;
    for (int d = 0; d < 3; ++d) {
      b.momentum[d] += give * atom->v[i][d];
      b.first_moment[d] += give * atom->x[i][d];
    }
    // The continuum takes the same share of the grain's stress x volume (its stress/atom value) as of its
    // mass: give/current of what it carried when measured (a twin's contact forces are weighted).
    for (int e = 0; e < 9; ++e) b.stress_volume[e] += give / current * state_[i][kTau + e];
    ++homogenized;
    if (label == kContinuum) {
      remove[i] = 1;
    } else {
      atom->type[i] = twin_of_[t];
      atom->rmass[i] = keep;
    }
  }

  // Stress training: a discrete cell whose grains do not yet carry their share of the continuum's
  // stress is held hybrid for another period (its points keep 1 - w of the mass, the rest becomes twins
  // below), so the continuum keeps carrying the load while the constraint drives the grains.
  double held = 0;
  if (training_.max_periods > 0)
    for (auto &kv : pools) {
      EnrichmentPool &pool = kv.second;
      if (pool.points.empty()) continue;
      double periods = 0.0;
      for (int i : pool.points) periods = std::max(periods, state_[i][kHeld]);
      if (mpm::release_cell(pool.stress, static_cast<int>(periods), training_)) continue;
      double twin_mass = 0.0;
      for (int i : pool.twins) twin_mass += atom->rmass[i];
      hybrid_twin_mass[kv.first] += twin_mass;
      std::vector<int> &pts = points_in_cell[kv.first];
      for (int i : pool.points) {
        state_[i][kShare] = 1.0 - w;
        state_[i][kHeld] = periods + 1.0;
        pts.push_back(i);
      }
      pool.points.clear();
      pool.twins.clear();
      ++held;
    }

  // The overlap test of new grains sees local and ghost grains as they are now: creating atoms below
  // overwrites ghost slots.
  const bool enrich = !pools.empty() && !templates_.empty();
  double rmax = 0.0;
  for (const Template &tp : templates_) rmax = std::max(rmax, tp.radius);
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; ++i)
    if (atom->type[i] != point_type_) rmax = std::max(rmax, atom->radius[i]);
  mpm::SpherePacker packer(2.0 * std::max(rmax, 1e-300));
  if (!templates_.empty())
    for (int i = 0; i < nall; ++i)
      if (atom->type[i] != point_type_ && (i >= nlocal0 || !remove[i])) packer.add(atom->x[i], atom->radius[i]);
  // New grains stay 2 rmax inside faces shared with another rank (or with a periodic image), so that
  // grains made at the same time on both sides cannot overlap.
  double lo[3], hi[3];
  {
    const mpm::Decomposition dec = host_decomposition();
    for (int d = 0; d < 3; ++d) {
      lo[d] = domain->sublo[d] + ((dec.at_lo[d] && !dec.periodic[d]) ? 0.0 : 2.0 * rmax);
      hi[d] = domain->subhi[d] - ((dec.at_hi[d] && !dec.periodic[d]) ? 0.0 : 2.0 * rmax);
    }
  }

  for (int f = 0; f < modify->nfix; ++f)
    if (modify->fix[f]->create_attribute) modify->fix[f]->pre_set_arrays();

  // ---- homogenization
  const mpm::DruckerPrager law(material_->params());
  for (const auto &kv : bins) {
    const CellKey &c = kv.first;
    const CellBin &b = kv.second;
    if (b.mass <= 0.0) continue;
    auto existing = points_in_cell.find(c);
    double total = 0.0;
    if (existing != points_in_cell.end())
      for (int i : existing->second) total += atom->rmass[i];
    // Into the cell's points, in proportion to their mass (density, mass / volume, is kept), when they are
    // a full set, at least half the incoming mass (a hybrid cell's points carry as much as its twins).
    // Remnants left by an enrichment are not: the grains' mass on them would make a few points many times
    // as heavy as the rest of the continuum's, so the grains get new points of their own beside them.
    if (total >= 0.5 * b.mass) {
      for (int i : existing->second) {
        const double m = atom->rmass[i], dm = b.mass * m / total;
        for (int d = 0; d < 3; ++d) atom->v[i][d] = (m * atom->v[i][d] + b.momentum[d] * m / total) / (m + dm);
        state_[i][kVol0] *= (m + dm) / m;
        atom->rmass[i] = m + dm;
      }
      continue;
    }
    // New points: ppc^3 at sub-cell centres in front of the walls, those inside this rank's subdomain when
    // there are any (a cell cut by a subdomain face gets points from both ranks, each with its own grains'
    // mass).
    std::vector<std::array<double, 3>> sites, inside;
    for (int a = 0; a < ppc_; ++a)
      for (int bb = 0; bb < ppc_; ++bb)
        for (int cc = 0; cc < ppc_; ++cc) {
          const std::array<double, 3> x = {origin[0] + (c.i + (a + 0.5) / ppc_) * h,
                                            origin[1] + (c.j + (bb + 0.5) / ppc_) * h,
                                            origin[2] + (c.k + (cc + 0.5) / ppc_) * h};
          // a cell cut by a wall gets points on the material's side only
          if (!clear_of_walls(x.data(), 0.0)) continue;
          sites.push_back(x);
          bool mine = true;
          for (int d = 0; d < 3; ++d) mine = mine && x[d] >= domain->sublo[d] && x[d] < domain->subhi[d];
          if (mine) inside.push_back(x);
        }
    if (sites.empty())  // every sub-cell centre is behind a wall: one point where the grains' mass was
      sites.push_back({b.first_moment[0] / b.mass, b.first_moment[1] / b.mass, b.first_moment[2] / b.mass});
    const auto &use = inside.empty() ? sites : inside;
    const double m = b.mass / use.size();
    // Cauchy stress of the material the grains leave behind, over the volume it fills as continuum.
    mpm::Mat3 sigma;
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) sigma(r, s) = b.stress_volume[3 * r + s] / (b.mass / rho_c);
    const mpm::Mat3 Fe = law.elastic_state_from_cauchy(sigma, 0.0);
    const mpm::Mat3 tau = law.kirchhoff(Fe);
    const double J = Fe.determinant();
    for (const auto &x : use) {
      const double v[3] = {b.momentum[0] / b.mass, b.momentum[1] / b.mass, b.momentum[2] / b.mass};
      const int n = create_element(point_type_, x.data(), point_radius_, rho_c, m, v, 1);
      double *st = state_[n];
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) {
          st[kF + 3 * r + s] = Fe(r, s);
          st[kTau + 3 * r + s] = tau(r, s);
        }
      st[kVol0] = (m / rho_c) / J;
      st[kShare] = b.share;
      ++points_created;
    }
  }

  // ---- enrichment
  if (!pools.empty()) {
    bool any_points = false;
    for (const auto &kv : pools) any_points |= !kv.second.points.empty();
    if (any_points && templates_.empty())
      deck_error_one(lmp, who(), "material points entered a discrete cell, and no keyword 'distribution' says "
                                 "which grains to make of them");
  }
  // A grain of template tp with its centre in cell c (and inside lo/hi): darts, and with `placement relax`
  // the least overlapping darts relaxed into the holes next to them (mpm/packing.h); the packer holds
  // local, ghost and new grains.
  mpm::PackingParams packing;
  packing.attempts = attempts_;
  packing.relaxed_starts = relaxed_placement_ ? std::min(attempts_, 30) : 0;
  auto uniform = [&] { return random_->uniform(); };
  auto admissible = [&](const double *x, double r) { return clear_of_walls(x, r); };
  auto place_grain = [&](const CellKey &c, const Template &tp, double *x) {
    const long ci[3] = {c.i, c.j, c.k};
    double blo[3], bhi[3];
    for (int d = 0; d < 3; ++d) {
      blo[d] = std::max(origin[d] + ci[d] * h, lo[d]);
      bhi[d] = std::min(origin[d] + (ci[d] + 1) * h, hi[d]);
    }
    return packer.place(tp.radius, blo, bhi, 2.0 * overlap_ * tp.radius, packing, uniform, admissible, x);
  };
  auto grain_mass = [](const Template &tp) { return tp.density * 4.0 / 3.0 * M_PI * tp.radius * tp.radius * tp.radius; };

  // Hybrid cells into which continuum material has flowed hold more point mass than (1 - w)/w times their
  // twins' mass: the excess becomes new twins (full mass m, rmass w m, taking w m from the points).
  if (!templates_.empty())
    for (const auto &kv : hybrid_twin_mass) {
      const CellKey &c = kv.first;
      std::vector<int> &pts = points_in_cell[c];
      double Mp = 0.0, P[3] = {0, 0, 0};
      for (int i : pts) {
        Mp += atom->rmass[i];
        for (int d = 0; d < 3; ++d) P[d] += atom->rmass[i] * atom->v[i][d];
      }
      if (Mp <= 0.0) continue;
      const double vpool[3] = {P[0] / Mp, P[1] / Mp, P[2] / Mp};
      double excess = Mp - (1.0 - w) / w * kv.second, taken = 0.0;
      while (true) {
        const Template &tp = draw_template();
        const double mg = grain_mass(tp);
        if (mg > excess || w * mg > Mp - taken) break;
        double x[3];
        if (!place_grain(c, tp, x)) break;
        create_element(twin_of_[tp.type], x, tp.radius, tp.density, w * mg, vpool, grain_mask_[tp.type]);
        taken += w * mg;
        excess -= mg;
        ++grains_created;
      }
      // Each point gives the same fraction of its mass (and so of its momentum) at unchanged density.
      if (taken > 0.0)
        for (int i : pts) {
          state_[i][kVol0] *= (Mp - taken) / Mp;
          atom->rmass[i] *= (Mp - taken) / Mp;
        }
    }

  if (enrich) {
    for (auto &kv : pools) {
      EnrichmentPool &pool = kv.second;
      if (pool.points.empty()) continue;  // hybrid grains in a discrete cell wait for continuum mass
      const CellKey &c = kv.first;
      double M = pool.mass, P[3] = {pool.momentum[0], pool.momentum[1], pool.momentum[2]};
      const double vpool[3] = {P[0] / M, P[1] / M, P[2] / M};
      for (int i : pool.twins) {
        const double full = full_grain_mass(i), need = full - atom->rmass[i];
        if (need > M) break;
        for (int d = 0; d < 3; ++d) {
          atom->v[i][d] = (atom->rmass[i] * atom->v[i][d] + need * vpool[d]) / full;
          P[d] -= need * vpool[d];
        }
        atom->rmass[i] = full;
        atom->type[i] = base_of_[atom->type[i]];
        M -= need;
        ++twins_restored;
      }
      while (M > 0.0) {
        const Template &tp = draw_template();
        const double mg = grain_mass(tp);
        if (mg > M) break;
        double x[3];
        if (!place_grain(c, tp, x)) break;
        create_element(tp.type, x, tp.radius, tp.density, mg, vpool, grain_mask_[tp.type]);
        for (int d = 0; d < 3; ++d) P[d] -= mg * vpool[d];
        M -= mg;
        ++grains_created;
      }
      // The rest stays on as few of the points as hold it at no more than their own mass (one point
      // carrying a rest larger than itself would be many times a point's mass), each keeping the same
      // fraction of its mass at unchanged density, with the rest's mean velocity; the others go.
      std::size_t kept = 0;
      double held_mass = 0.0;
      while (M > 0.0 && kept < pool.points.size() && held_mass < M) held_mass += atom->rmass[pool.points[kept++]];
      const double keep = kept > 0 ? M / held_mass : 0.0;
      for (std::size_t k = 0; k < pool.points.size(); ++k) {
        const int i = pool.points[k];
        if (k < kept) {
          state_[i][kVol0] *= keep;
          atom->rmass[i] *= keep;
          for (int d = 0; d < 3; ++d) atom->v[i][d] = P[d] / M;
        } else {
          remove[i] = 1;
          ++points_removed;
        }
      }
    }
  }

  // Delete what was converted (the last atom moves into the hole; fixes' arrays follow through copy()).
  remove.resize(atom->nlocal, 0);
  int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal;) {
    if (remove[i]) {
      atom->avec->copy(nlocal - 1, i, 1);
      remove[i] = remove[nlocal - 1];
      --nlocal;
    } else {
      ++i;
    }
  }
  atom->nlocal = nlocal;
  finish_atom_count_change();

  double mine[6] = {homogenized, points_created, grains_created, points_removed, twins_restored, held}, all[6];
  MPI_Allreduce(mine, all, 6, MPI_DOUBLE, MPI_SUM, world);
  for (int k = 0; k < 6; ++k) last_conversion_[k] = all[k];
  ++conversions_total_;
  if (comm->me == 0) {
    char line[320];
    std::snprintf(line, sizeof line,
                  "%s: step " BIGINT_FORMAT ": %.0f grains homogenized into %.0f new material points; %.0f points "
                  "enriched into %.0f new grains, %.0f hybrid grains restored; %.0f cells held for training\n",
                  who().c_str(), update->ntimestep, all[0], all[1], all[3], all[2], all[4], all[5]);
    if (screen) std::fputs(line, screen);
    if (logfile) std::fputs(line, logfile);
  }
}

// Appends an atom the way fix insert does, with every create_attribute fix's per-atom data set.
int FixHybridCoupling::create_element(int type, const double *x, double radius, double density, double mass,
                                      const double *v, int mask) {
  atom->avec->create_atom(type, const_cast<double *>(x));
  const int n = atom->nlocal - 1;
  atom->mask[n] = mask;
  for (int d = 0; d < 3; ++d) {
    atom->v[n][d] = v[d];
    atom->omega[n][d] = 0.0;
  }
  atom->radius[n] = radius;
  atom->density[n] = density;
  atom->rmass[n] = mass;
  for (int f = 0; f < modify->nfix; ++f)
    if (modify->fix[f]->create_attribute) modify->fix[f]->set_arrays(n);
  return n;
}

bool FixHybridCoupling::clear_of_walls(const double *x, double r) const {
  const Eigen::Vector3d p(x[0], x[1], x[2]);
  for (const mpm::Wall &wall : solver_->walls()) {
    Eigen::Vector3d normal;
    if (wall.distance(p, solver_->time(), normal) < r * (1.0 - 2.0 * overlap_)) return false;
  }
  return true;
}

const FixHybridCoupling::Template &FixHybridCoupling::draw_template() {
  const double u = random_->uniform();
  for (const Template &t : templates_)
    if (u < t.cumulative) return t;
  return templates_.back();
}

void FixHybridCoupling::finish_atom_count_change() {
  atom->tag_extend();
  bigint n = atom->nlocal;
  MPI_Allreduce(&n, &atom->natoms, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (atom->map_style) {
    atom->nghost = 0;
    atom->map_init();
    atom->map_set();
  }
}

// ------------------------------------------------------------------------------------------------
// Per-atom state

void FixHybridCoupling::reset_state(int i) {
  double *s = state_[i];
  for (int e = 0; e < kState; ++e) s[e] = 0.0;
  s[kF + 0] = s[kF + 4] = s[kF + 8] = 1.0;
  s[kShare] = 1.0;
}

void FixHybridCoupling::grow_arrays(int nmax) {
  memory->grow(state_, nmax, kState, "hybrid/coupling:state");
  memory->grow(zone_, nmax, 2, "hybrid/coupling:zone");
  array_atom = zone_;
}

void FixHybridCoupling::copy_arrays(int i, int j, int) {
  std::memcpy(state_[j], state_[i], sizeof(double) * kState);
  zone_[j][0] = zone_[i][0];
  zone_[j][1] = zone_[i][1];
}

void FixHybridCoupling::set_arrays(int i) {
  reset_state(i);
  zone_[i][0] = 0.0;
  zone_[i][1] = 1.0;
}

// For dump custom: f_ID[1] = role (0 discrete grain, 1 hybrid grain, 2 material point; -1 other atoms),
// f_ID[2] = the share of the material this element carries (grain: its weight; point: its continuum share).
void FixHybridCoupling::refresh_zone_output() {
  zone_output_current_ = true;
  for (int i = 0; i < atom->nlocal; ++i) {
    const int t = atom->type[i];
    if (t == point_type_) {
      zone_[i][0] = 2.0;
      zone_[i][1] = state_[i][kShare];
    } else if (base_of_[t]) {
      zone_[i][0] = 1.0;
      zone_[i][1] = atom->rmass[i] / full_grain_mass(i);
    } else if (twin_of_[t]) {
      zone_[i][0] = 0.0;
      zone_[i][1] = atom->rmass[i] / full_grain_mass(i);
    } else {
      zone_[i][0] = -1.0;
      zone_[i][1] = 0.0;
    }
  }
}

int FixHybridCoupling::pack_exchange(int i, double *buf) {
  std::memcpy(buf, state_[i], sizeof(double) * kState);
  return kState;
}

int FixHybridCoupling::unpack_exchange(int n, double *buf) {
  std::memcpy(state_[n], buf, sizeof(double) * kState);
  return kState;
}

int FixHybridCoupling::pack_restart(int i, double *buf) {
  buf[0] = kState + 1;
  std::memcpy(buf + 1, state_[i], sizeof(double) * kState);
  return kState + 1;
}

void FixHybridCoupling::unpack_restart(int n, int nth) {
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; ++k) m += static_cast<int>(extra[n][m]);
  // A restart file of another version holds another number of per-atom values: refuse it rather than
  // read the next fix's data as this one's.
  if (static_cast<int>(extra[n][m]) != kState + 1)
    deck_error_one(lmp, who(), "the restart file holds " + std::to_string(static_cast<int>(extra[n][m]) - 1) +
                                   " per-atom values, this version " + std::to_string(kState) +
                                   ": it was written by another version of liggghts-hybrid");
  std::memcpy(state_[n], &extra[n][m + 1], sizeof(double) * kState);
}

// Global restart record, version 4: {4, conversion pending, conversions so far, step of the next
// conversion, number of oracle labels, then i j k label of each cell, number of cells oracle 2 has
// flagged at its last updates in a row, then i j k count of each}. Version 3 had no flag counts;
// version 2 (before the schedule and the labels were kept) was {2, pending, conversions}.
namespace {
constexpr double kRestartVersion = 4;
}

void FixHybridCoupling::write_restart(FILE *fp) {
  // Every rank's oracle labels and flag counts, gathered where the file is written.
  auto records = [](const auto &cells) {  // i j k value of each cell
    std::vector<double> out;
    for (const auto &kv : cells)
      out.insert(out.end(), {static_cast<double>(kv.first.i), static_cast<double>(kv.first.j),
                             static_cast<double>(kv.first.k), static_cast<double>(static_cast<int>(kv.second))});
    return out;
  };
  std::vector<double> labels, runs;
  if (oracle_) {
    labels = records(oracle_->owned_labels());
    runs = records(oracle_->owned_flag_runs());
  }
  const std::vector<double> all_labels = gather_doubles(world, labels, false);
  const std::vector<double> all_runs = gather_doubles(world, runs, false);
  if (comm->me != 0) return;
  std::vector<double> list = {kRestartVersion, conversion_pending_ ? 1.0 : 0.0, static_cast<double>(conversions_total_),
                              static_cast<double>(next_conversion_), static_cast<double>(all_labels.size() / 4)};
  list.insert(list.end(), all_labels.begin(), all_labels.end());
  list.push_back(static_cast<double>(all_runs.size() / 4));
  list.insert(list.end(), all_runs.begin(), all_runs.end());
  const int size = static_cast<int>(list.size() * sizeof(double));
  std::fwrite(&size, sizeof(int), 1, fp);
  std::fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixHybridCoupling::restart(char *buf) {
  const double *list = reinterpret_cast<const double *>(buf);
  if (list[0] != 2 && list[0] != 3 && list[0] != kRestartVersion)
    deck_error(lmp, who(), "the restart file's global record has version " + std::to_string(list[0]) +
                               ", this version reads 2 to 4: it was written by another version of liggghts-hybrid");
  conversion_pending_ = list[1] != 0.0;
  conversions_total_ = static_cast<long>(list[2]);
  if (list[0] == 2) return;  // no schedule, no labels: the next conversion is `every` steps after the restart
  next_conversion_ = static_cast<LAMMPS_NS::bigint>(list[3]);
  auto cell = [](const double *r) {
    return mpm::CellIndex{static_cast<long>(r[0]), static_cast<long>(r[1]), static_cast<long>(r[2])};
  };
  const long nlabels = static_cast<long>(list[4]);
  restored_labels_.clear();
  for (long c = 0; c < nlabels; ++c) {
    const double *r = list + 5 + 4 * c;
    restored_labels_.emplace_back(cell(r), static_cast<mpm::Zone>(static_cast<int>(r[3])));
  }
  restored_flag_runs_.clear();
  if (list[0] == 3) return;  // no flag counts: oracle 2 counts from the restart
  const double *runs = list + 5 + 4 * nlabels;
  const long nruns = static_cast<long>(runs[0]);
  for (long c = 0; c < nruns; ++c) {
    const double *r = runs + 1 + 4 * c;
    restored_flag_runs_.emplace_back(cell(r), static_cast<int>(r[3]));
  }
}

// Global diagnostics for thermo_style: f_ID[1..30] (doc/fix_hybrid_coupling.md).
double FixHybridCoupling::compute_vector(int n) {
  // thermo asks for the entries one by one: reduce once per step.
  if (vector_step_ == update->ntimestep) return vector_cache_[n];
  double local[kVectorSize] = {0};
  for (int i = 0; i < atom->nlocal; ++i) {
    const int t = atom->type[i];
    const double m = atom->rmass[i];
    int slot = -1;
    if (t == point_type_)
      slot = 2;
    else if (base_of_[t])
      slot = 1;
    else if (twin_of_[t])
      slot = 0;
    if (slot >= 0) {
      local[slot] += 1;
      local[3 + slot] += m;
    }
    if (slot == 1)
      for (int d = 0; d < 3; ++d) local[17 + d] += m * atom->x[i][d];
    local[6] += m;
    for (int d = 0; d < 3; ++d) local[7 + d] += m * atom->v[i][d];
  }
  local[12] = static_cast<double>(coupled_last_);
  double sums[kVectorSize];
  MPI_Allreduce(local, sums, kVectorSize, MPI_DOUBLE, MPI_SUM, world);
  sums[10] = last_conversion_[0];
  sums[11] = last_conversion_[1];
  sums[21] = last_conversion_[2];
  sums[22] = last_conversion_[3];
  sums[23] = last_conversion_[4];
  MPI_Allreduce(&mpm_seconds_, &sums[13], 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&coupling_seconds_, &sums[20], 1, MPI_DOUBLE, MPI_MAX, world);
  for (int k = 0; k < 3; ++k) sums[24 + k] = cells_by_label_[k];
  MPI_Allreduce(&conversion_seconds_, &sums[27], 1, MPI_DOUBLE, MPI_MAX, world);
  sums[28] = last_conversion_[5];
  sums[29] = continuum_steps_;
  MPI_Allreduce(&coupling_exchange_seconds_, &sums[30], 1, MPI_DOUBLE, MPI_MAX, world);
  sums[31] = cells_by_label_[3];
  sums[32] = oracle_ ? oracle_->mean_rate() : 0.0;  // the same on every rank
  MPI_Allreduce(wall_force_, &sums[14], 3, MPI_DOUBLE, MPI_SUM, world);
  for (int d = 0; d < 3; ++d) sums[17 + d] = sums[4] > 0 ? sums[17 + d] / sums[4] : 0.0;  // hybrid band's centre
  std::memcpy(vector_cache_, sums, sizeof sums);
  vector_step_ = update->ntimestep;
  return sums[n];
}

double FixHybridCoupling::max_rad(int type) {
  double mine = 0.0, all = 0.0;
  if (type == point_type_) {
    mine = point_radius_;
  } else if (type >= 1 && type < static_cast<int>(base_of_.size()) && (base_of_[type] || twin_of_[type])) {
    const int base = base_of_[type] ? base_of_[type] : type, twin = twin_of_[base];
    for (int i = 0; i < atom->nlocal; ++i)
      if (atom->type[i] == base || atom->type[i] == twin) mine = std::max(mine, atom->radius[i]);
    // grains yet to be inserted (fix insert templates) of the base type
    for (int f = 0; f < modify->nfix; ++f)
      if (modify->fix[f] != this) mine = std::max(mine, modify->fix[f]->max_rad(base));
  }
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_MAX, world);
  return all;
}

int FixHybridCoupling::min_type() {
  int lo = point_type_;
  for (int t = 1; t < static_cast<int>(twin_of_.size()); ++t)
    if (twin_of_[t] || base_of_[t]) lo = std::min(lo, t);
  return lo;
}

int FixHybridCoupling::max_type() {
  int hi = point_type_;
  for (int t = 1; t < static_cast<int>(twin_of_.size()); ++t)
    if (twin_of_[t] || base_of_[t]) hi = std::max(hi, t);
  return hi;
}

double FixHybridCoupling::memory_usage() {
  return static_cast<double>(atom->nmax) * kState * sizeof(double) +
         (solver_ ? static_cast<double>(solver_->grid().allocated_bytes()) : 0.0) +
         (coupling_ ? static_cast<double>(coupling_->grid().allocated_bytes()) : 0.0);
}

}  // namespace liggghts_hybrid
