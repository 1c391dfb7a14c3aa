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
#include "fix_mesh_surface.h"
#include "fix_property_global.h"
#include "fix_wall_gran.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "primitive_wall.h"
#include "region.h"
#include "tri_mesh.h"
#include "update.h"

#include "deck_args.h"
#include "fixes/fix_mpm_material.h"
#include "mpm/errors.h"

using namespace LAMMPS_NS;
using namespace LAMMPS_NS::FixConst;

namespace liggghts_hybrid {

namespace {

// Reads Neighbor's protected type-exclusion list (`neigh_modify exclude type I J`) without an instance:
// a pointer-to-member formed through a derived class applies to the base object.
struct NeighborExclusions : Neighbor {
  static int count(Neighbor *n) { return n->*(&NeighborExclusions::nex_type); }
  static int *first(Neighbor *n) { return n->*(&NeighborExclusions::ex1_type); }
  static int *second(Neighbor *n) { return n->*(&NeighborExclusions::ex2_type); }
};

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct CellKey {
  long i, j, k;
  bool operator==(const CellKey &o) const { return i == o.i && j == o.j && k == o.k; }
};
struct CellHash {
  std::size_t operator()(const CellKey &c) const {
    return static_cast<std::size_t>(c.i) * 73856093u ^ static_cast<std::size_t>(c.j) * 19349663u ^
           static_cast<std::size_t>(c.k) * 83492791u;
  }
};

// What the grains of one cell hand to the continuum in a conversion.
struct CellBin {
  double mass = 0.0;
  double momentum[3] = {0, 0, 0};
  double stress_volume[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // share of the grains' stress x volume [Pa m^3]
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
  bool have_cell = false;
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
    } else if (kw == "convert_at_start") {
      convert_at_start_ = a.yes_no(kw);
    } else if (kw == "cfl") {
      solver_params_.cfl = a.real(kw, 0, 1, true);
    } else if (kw == "local_damping") {
      solver_params_.local_damping = a.real(kw, 0, 1, false, true);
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
  try {
    solver_params_.validate();
  } catch (const mpm::ParameterError &e) {
    a.fail(e.what());
  }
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
  check_host_configuration();
  read_gravity();

  mpm::SolverParams sp = solver_params_;
  sp.migration_margin = neighbor->skin;  // points move up to skin/2 between re-neighbour steps; margin doubled
  try {
    solver_ = std::make_unique<mpm::Solver>(sp, material_->params(), host_decomposition());
    coupling_ = std::make_unique<mpm::Coupling>(*solver_);
    coupling_->set_decomposition(host_decomposition());
  } catch (const mpm::ParameterError &e) {
    deck_error(lmp, who(), e.what());
  } catch (const mpm::DomainError &e) {
    std::ostringstream v;
    v << solver_params_.h;
    deck_error(lmp, who(), "keyword 'cell' value '" + v.str() + "': " + e.what());
  }
  build_walls();

  stress_ = modify->find_compute_id(stress_id_.c_str());
  if (conversion_pending_ && stress_) stress_->addstep(update->ntimestep);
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
    }
    if (std::strncmp(fix->style, "mesh/surface", 12) == 0 && fix->groupbit == 1)
      deck_error(lmp, who(), std::string("fix ") + fix->id +
                                 " (mesh/surface) is on group all, so material points would touch the mesh; "
                                 "define it on the group of the grains");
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

void FixHybridCoupling::read_gravity() {
  for (int d = 0; d < 3; ++d) solver_params_.gravity[d] = 0.0;
  for (int f = 0; f < modify->nfix; ++f) {
    if (std::strcmp(modify->fix[f]->style, "gravity") != 0) continue;
    double g[3];
    static_cast<FixGravity *>(modify->fix[f])->get_gravity(g);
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
  solver_->walls().clear();
  const int ntypes = atom->ntypes;
  FixPropertyGlobal *mu = static_cast<FixPropertyGlobal *>(
      modify->find_fix_property("coefficientFriction", "property/global", "peratomtypepair", ntypes, ntypes, style));
  int grain_type = 0;
  for (int t = 1; t <= ntypes && !grain_type; ++t)
    if (twin_of_[t]) grain_type = t;
  auto make_wall = [&](std::shared_ptr<const mpm::WallGeometry> g, int wall_type) {
    mpm::Wall w;
    w.geometry = std::move(g);
    w.contact = mpm::WallContact::Coulomb;
    w.friction = mu->compute_array(wall_type - 1, grain_type - 1);
    solver_->add_wall(w);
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
    const std::string wid = modify->fix[f]->id;
    if (!wall->is_mesh_wall()) {
      PrimitiveWall *pw = wall->primitiveWall();
      if (pw->axis() >= 0) {
        deck_error(lmp, who(), "fix " + wid +
                                   " is a cylinder primitive; only plane primitives and meshes bound the continuum "
                                   "in this version (use a mesh/surface cylinder)");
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
      make_wall(std::make_shared<mpm::HalfSpace>(point, normal), wall->atom_type_wall());
    } else {
      for (int m = 0; m < wall->n_meshes(); ++m) {
        FixMeshSurface *mesh = wall->mesh_list()[m];
        TriMesh *tm = mesh->triMesh();
        if (tm->isMoving())
          deck_error(lmp, who(), std::string("fix ") + mesh->id +
                                     ": moving meshes do not bound the continuum in this version");
        std::vector<double> local;
        for (int t = 0; t < tm->sizeLocal(); ++t)
          for (int j = 0; j < 3; ++j) {
            double x[3];
            tm->node(t, j, x);
            local.insert(local.end(), x, x + 3);
          }
        // The whole mesh on every rank: its size is the geometry's, not the particle count's.
        int n = static_cast<int>(local.size());
        std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0);
        MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
        for (int r = 1; r < comm->nprocs; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
        std::vector<double> all(offsets.back() + counts.back());
        MPI_Allgatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, world);
        const double h = solver_params_.h;
        make_wall(std::make_shared<mpm::TriangleSoupDistance>(all, 0.5 * h, 3.0 * h), mesh->atomTypeWall());
      }
    }
  }
}

void FixHybridCoupling::check_time_step() {
  collect_elements();
  try {
    mpm::ParticleViews p = point_views();
    solver_->check_time_step(update->dt, p);
  } catch (const mpm::TimeStepError &e) {
    std::ostringstream v;
    v << solver_params_.h;
    deck_error(lmp, who(), std::string(e.what()) + " (keyword 'cell' value '" + v.str() +
                               "', material '" + material_id_ + "'): lower the timestep or coarsen the cell");
  }
}

void FixHybridCoupling::setup(int) {
  solver_->set_decomposition(host_decomposition());
  coupling_->set_decomposition(host_decomposition());
  refresh_zone_output();
  check_time_step();
  if (conversion_pending_) {
    // Contact stress of this configuration, carried by each grain into the conversion of the next step
    // (atoms may only be created and deleted in pre_exchange of a re-neighbour step).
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
    next_reneighbor = update->ntimestep + 1;
  }
}

void FixHybridCoupling::pre_neighbor() {
  // Shrink-wrapped boxes change the subdomains at re-neighbouring; the grid follows.
  solver_->set_decomposition(host_decomposition());
  coupling_->set_decomposition(host_decomposition());
}

// ------------------------------------------------------------------------------------------------
// The coupled step: LIGGGHTS has advanced the grains (velocity Verlet, contacts, walls, gravity) by
// the time end_of_step runs; the continuum advances here and the two are made to agree.

void FixHybridCoupling::end_of_step() {
  const Clock::time_point t0 = Clock::now();
  collect_elements();
  solver_->reset_wall_impulse();
  try {
    mpm_particles_to_grid();
    mpm_grid_update_and_walls();
    const Clock::time_point tc = Clock::now();
    couple_grains();
    coupling_seconds_ += seconds_since(tc);
    mpm_grid_to_particles_and_advect();
  } catch (const mpm::DomainError &e) {
    deck_error_one(lmp, who(), e.what());
  }
  for (int d = 0; d < 3; ++d) wall_force_[d] = -solver_->wall_impulse()[d] / update->dt;
  refresh_zone_output();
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
  solver_->set_time(update->atime + (update->ntimestep - update->atimestep) * update->dt);
  mpm::ParticleViews p = point_views();
  solver_->particles_to_grid(p);
  solver_->reverse_exchange();
}

void FixHybridCoupling::mpm_grid_update_and_walls() {
  solver_->grid_update(update->dt);
  solver_->apply_boundary_conditions();
  solver_->forward_exchange();
}

void FixHybridCoupling::couple_grains() {
  mpm::GrainViews g = grain_views();
  const mpm::CouplingSummary s = coupling_->grains_to_grid(solver_->grid(), g, candidate_.data(), coupled_.data());
  coupling_->reverse_exchange();
  shared_nodes_last_ = coupling_->constrain(solver_->grid());
  solver_->apply_boundary_conditions();  // walls act on the common velocity (method.md section 3, stage 10)
  coupling_->adopt_velocity(solver_->grid());
  solver_->forward_exchange();
  coupling_->forward_exchange();
  // LIGGGHTS integrates with velocity Verlet: a grain's displacement this step is dt (v^n + v^{n+1})/2.
  coupling_->grid_to_grains(g, coupled_.data(), 0.5 * update->dt);
  coupled_last_ = s.coupled_grains;
}

void FixHybridCoupling::mpm_grid_to_particles_and_advect() {
  mpm::ParticleViews p = point_views();
  solver_->grid_to_particles(p, update->dt);
  solver_->return_mapping(p);
  solver_->advect(p, update->dt);
}

// ------------------------------------------------------------------------------------------------
// Zones and conversions

FixHybridCoupling::Label FixHybridCoupling::label_at(const double *x) const {
  const double h = solver_params_.h;
  double c[3];
  for (int d = 0; d < 3; ++d) {
    const double o = solver_params_.origin[d];
    c[d] = o + (std::floor((x[d] - o) / h) + 0.5) * h;
  }
  Label label = kDiscrete;
  for (const Pin &p : pins_)
    if (domain->regions[p.region]->match(c[0], c[1], c[2])) label = p.label;
  return label;
}

double FixHybridCoupling::full_grain_mass(int i) const {
  const double r = atom->radius[i];
  return atom->density[i] * 4.0 / 3.0 * M_PI * r * r * r;
}

void FixHybridCoupling::pre_exchange() {
  if (!conversion_pending_ || update->ntimestep != next_reneighbor) return;
  convert_by_labels();
  conversion_pending_ = false;
}

// Grains in continuum cells become material points; grains in hybrid cells become their twin type and
// hand (1 - w) of their mass to material points. Per cell, the points get exactly the mass and momentum
// the grains gave up, and the cell's contact stress as elastic state.
void FixHybridCoupling::convert_by_labels() {
  for (Pin &p : pins_) domain->regions[p.region]->prematch();
  const double h = solver_params_.h, w = hybrid_weight_;
  const double rho_c = material_->params().density;
  std::unordered_map<CellKey, CellBin, CellHash> bins;
  std::vector<char> remove(atom->nlocal, 0);
  int nlocal = atom->nlocal;
  double removed = 0, reweighted = 0;
  for (int i = 0; i < nlocal; ++i) {
    const int t = atom->type[i];
    if (t == point_type_ || !(twin_of_[t] || base_of_[t])) continue;
    const Label label = label_at(atom->x[i]);
    if (label == kDiscrete) continue;
    const double full = full_grain_mass(i);
    const double current = atom->rmass[i];
    const double keep = label == kContinuum ? 0.0 : w * full;
    if (label == kHybrid && base_of_[t]) continue;  // already hybrid
    const double give = current - keep;
    CellKey key{static_cast<long>(std::floor((atom->x[i][0] - solver_params_.origin[0]) / h)),
                static_cast<long>(std::floor((atom->x[i][1] - solver_params_.origin[1]) / h)),
                static_cast<long>(std::floor((atom->x[i][2] - solver_params_.origin[2]) / h))};
    CellBin &b = bins[key];
    b.share = label == kContinuum ? 1.0 : 1.0 - w;
    b.mass += give;
    for (int d = 0; d < 3; ++d) b.momentum[d] += give * atom->v[i][d];
    // The continuum takes the same share of the grain's stress x volume (its stress/atom value) as of its
    // mass: give/current of what it carried when measured (a twin's contact forces are weighted).
    for (int e = 0; e < 9; ++e) b.stress_volume[e] += give / current * state_[i][kTau + e];
    if (label == kContinuum) {
      remove[i] = 1;
      ++removed;
    } else {
      atom->type[i] = twin_of_[t];
      atom->rmass[i] = keep;
      ++reweighted;
    }
  }
  // Delete converted grains (copy the last atom into the hole; fixes' arrays follow through copy()).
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

  // New points: ppc^3 per cell at sub-cell centres, those inside this rank's subdomain when there are
  // any (a cell cut by a subdomain face gets points from both ranks, each with its own grains' mass).
  const mpm::DruckerPrager law(material_->params());
  double created = 0;
  for (int f = 0; f < modify->nfix; ++f)
    if (modify->fix[f]->create_attribute) modify->fix[f]->pre_set_arrays();
  for (const auto &kv : bins) {
    const CellKey &c = kv.first;
    const CellBin &b = kv.second;
    if (b.mass <= 0.0) continue;
    std::vector<std::array<double, 3>> sites, inside;
    for (int a = 0; a < ppc_; ++a)
      for (int bb = 0; bb < ppc_; ++bb)
        for (int cc = 0; cc < ppc_; ++cc) {
          const std::array<double, 3> x = {solver_params_.origin[0] + (c.i + (a + 0.5) / ppc_) * h,
                                            solver_params_.origin[1] + (c.j + (bb + 0.5) / ppc_) * h,
                                            solver_params_.origin[2] + (c.k + (cc + 0.5) / ppc_) * h};
          sites.push_back(x);
          bool mine = true;
          for (int d = 0; d < 3; ++d) mine = mine && x[d] >= domain->sublo[d] && x[d] < domain->subhi[d];
          if (mine) inside.push_back(x);
        }
    const auto &use = inside.empty() ? sites : inside;
    const double m = b.mass / use.size();
    // Cauchy stress of the material the grains leave behind, over the volume it fills as continuum.
    mpm::Mat3 sigma;
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) sigma(r, s) = b.stress_volume[3 * r + s] / (b.mass / rho_c);
    mpm::Mat3 Fe = law.elastic_state_from_cauchy(sigma, 0.0);
    const double J = Fe.determinant();
    for (const auto &x : use) {
      atom->avec->create_atom(point_type_, const_cast<double *>(x.data()));
      const int n = atom->nlocal - 1;
      atom->mask[n] = 1;
      for (int d = 0; d < 3; ++d) {
        atom->v[n][d] = b.momentum[d] / b.mass;
        atom->omega[n][d] = 0.0;
      }
      atom->radius[n] = point_radius_;
      atom->density[n] = rho_c;
      atom->rmass[n] = m;
      for (int f = 0; f < modify->nfix; ++f)
        if (modify->fix[f]->create_attribute) modify->fix[f]->set_arrays(n);
      double *st = state_[n];
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) st[kF + 3 * r + s] = Fe(r, s);
      st[kVol0] = (m / rho_c) / J;
      st[kShare] = b.share;
      const mpm::Mat3 tau = law.kirchhoff(Fe);
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) st[kTau + 3 * r + s] = tau(r, s);
      ++created;
    }
  }
  finish_atom_count_change();
  double mine[2] = {removed + reweighted, created}, all[2];
  MPI_Allreduce(mine, all, 2, MPI_DOUBLE, MPI_SUM, world);
  last_conversion_[0] = all[0];
  last_conversion_[1] = all[1];
  ++conversions_total_;
  if (comm->me == 0) {
    char line[256];
    std::snprintf(line, sizeof line, "%s: converted %.0f grains into %.0f material points at step " BIGINT_FORMAT "\n",
                  who().c_str(), all[0], all[1], update->ntimestep);
    if (screen) std::fputs(line, screen);
    if (logfile) std::fputs(line, logfile);
  }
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
  std::memcpy(state_[n], &extra[n][m + 1], sizeof(double) * kState);
}

void FixHybridCoupling::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  const double list[3] = {2, conversion_pending_ ? 1.0 : 0.0, static_cast<double>(conversions_total_)};
  const int size = sizeof list;
  std::fwrite(&size, sizeof(int), 1, fp);
  std::fwrite(list, sizeof list, 1, fp);
}

void FixHybridCoupling::restart(char *buf) {
  const double *list = reinterpret_cast<const double *>(buf);
  conversion_pending_ = list[1] != 0.0;
  conversions_total_ = static_cast<long>(list[2]);
}

// Global diagnostics for thermo_style: f_ID[1..21] (doc/fix_hybrid_coupling.md).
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
  MPI_Allreduce(&mpm_seconds_, &sums[13], 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&coupling_seconds_, &sums[20], 1, MPI_DOUBLE, MPI_MAX, world);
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
