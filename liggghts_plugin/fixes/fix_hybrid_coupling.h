// fix ID group hybrid/coupling material MAT cell H point_type T twin BASE TWIN [twin ...] keyword value ...
//
// The DEM-MPM coupler (method.md section 3). Material points are LIGGGHTS atoms of point_type; their
// MPM state lives in this fix's per-atom arrays, which migrate and restart with the atoms. The grid is
// decomposed like LIGGGHTS's subdomains. Grains in a hybrid cell are of their type's twin (half Young's
// modulus, rmass scaled by the hybrid weight), so that LIGGGHTS's own contact forces stay equal and
// opposite between grains of different weight. See doc/fix_hybrid_coupling.md for keywords and the
// hook that runs each stage.
#pragma once

#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "fix.h"
#include "lmptype.h"
#include "mpm/coupling.h"
#include "mpm/errors.h"
#include "mpm/oracle.h"
#include "mpm/solver.h"
#include "mpm/training.h"

namespace LAMMPS_NS {
class Compute;
class FixWallGran;
class RanPark;
class TriMesh;
}  // namespace LAMMPS_NS

namespace liggghts_hybrid {

class FixMpmMaterial;

class FixHybridCoupling : public LAMMPS_NS::Fix {
 public:
  struct CellKey {
    long i, j, k;
    bool operator==(const CellKey &o) const { return i == o.i && j == o.j && k == o.k; }
  };
  enum Label { kDiscrete = 0, kHybrid = 1, kContinuum = 2 };
  /// Per-atom doubles. Points: F (9), C (9), tau (9), hardening q, volume correction, reference volume,
  /// continuum share w_c, conversion periods spent held in a discrete cell for stress training. Grains
  /// use the tau slots to carry their contact stress into a conversion.
  static constexpr int kState = 32;
  static constexpr int kF = 0, kC = 9, kTau = 18, kQ = 27, kVc = 28, kVol0 = 29, kShare = 30, kHeld = 31;
  /// compute_vector entries (doc/fix_hybrid_coupling.md lists them).
  static constexpr int kVectorSize = 33;

  FixHybridCoupling(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);
  ~FixHybridCoupling() override;

  int setmask() override;
  void init() override;
  void setup(int) override;
  void pre_exchange() override;
  void pre_neighbor() override;
  void end_of_step() override;
  int modify_param(int narg, char **arg) override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override { return kState + 1; }
  int maxsize_restart() override { return kState + 1; }
  void write_restart(FILE *) override;
  void restart(char *) override;
  double compute_vector(int) override;
  /// Pair cut-offs: a twin type holds grains as large as its base type's (none exist at init), and
  /// material points are small. Collective: LIGGGHTS's pair init calls it on every rank for every type.
  double max_rad(int type) override;
  /// LIGGGHTS sizes its per-type-pair contact tables (Yeff, Geff, ...) by the largest type present at
  /// init among atoms and fixes; twins and points appear only at the conversion, so they are declared.
  int min_type() override;
  int max_type() override;
  double memory_usage() override;

  /// Label of the grid cell holding x: the last pin whose region contains the cell centre, else the
  /// oracle's label from the last conversion (keyword 'oracle'; hybrid where that is continuum next to a
  /// cell pinned discrete), else discrete. Cached per cell for one conversion.
  Label label_at(const double *x) const;
  int point_type() const { return point_type_; }
  bool is_twin(int type) const { return type >= 1 && type < static_cast<int>(base_of_.size()) && base_of_[type] > 0; }

 private:
  struct Pin {
    std::string region_id;
    int region = -1;
    Label label = kDiscrete;
  };

  // ---- set-up
  void parse(int narg, char **arg);
  void check_host_configuration();
  void read_gravity();
  void build_walls();
  void follow_moving_meshes();
  mpm::Decomposition host_decomposition() const;
  void follow_decomposition();
  [[noreturn]] void cell_error(const mpm::DomainError &e);
  void check_time_step();

  // ---- coupled step (end_of_step), in order
  void collect_elements();
  void mpm_particles_to_grid();
  void mpm_grid_update_and_walls(bool first_substep);
  void couple_grains();
  bool continuum_step_due() const;
  void finish_continuum_step();
  void mpm_grid_to_particles_and_advect(double step);

  // ---- conversions (pre_exchange of a forced re-neighbour step)
  struct Template {  // a grain kind of the deck's particle distribution, for enrichment
    int type;
    double radius, density, cumulative;  // cumulative number fraction
  };
  void read_distribution();
  void schedule_next_conversion();
  void stash_contact_stress();
  void run_oracle();
  void convert_by_labels();
  int create_element(int type, const double *x, double radius, double density, double mass, const double *v,
                     int mask);
  bool clear_of_walls(const double *x, double r) const;
  const Template &draw_template();
  void refresh_zone_output();
  void relax_held_points(int host_steps);
  void finish_atom_count_change();
  void reset_state(int i);
  double full_grain_mass(int i) const;

  mpm::ParticleViews point_views();
  mpm::GrainViews grain_views();
  std::string who() const;

  // deck
  std::string material_id_;
  FixMpmMaterial *material_ = nullptr;
  mpm::SolverParams solver_params_;
  int ppc_ = 2;
  double hybrid_weight_ = 0.5;
  int point_type_ = 0;
  std::vector<int> twin_of_, base_of_;  // by type (1-based); 0 = none
  std::vector<Pin> pins_;
  std::vector<std::string> sticky_walls_;  // wall/gran fix ids the continuum sticks to (keyword 'sticky')
  // wall/gran fix id -> the continuum's Coulomb friction on it (keyword 'wall_friction')
  std::vector<std::pair<std::string, double>> wall_friction_;
  bool convert_at_start_ = true;
  int every_ = 0;             // conversion period [steps]; 0: only at the start
  int mpm_every_ = 1;         // host steps per continuum step (keyword 'mpm_every')
  int substeps_ = 0;          // host steps taken on the grid of the continuum step under way
  double continuum_steps_ = 0.0;  // continuum steps finished since the fix was created
  std::string distribution_id_;
  double overlap_ = 0.01;     // largest overlap of a new grain, as a fraction of its diameter
  int attempts_ = 30;         // dart throws per new grain
  bool relaxed_placement_ = false;  // placement relax: darts that miss are relaxed into holes (mpm/packing.h)
  int seed_ = 0;
  std::vector<Template> templates_;
  std::unique_ptr<LAMMPS_NS::RanPark> random_;
  std::vector<int> grain_mask_;  // group bits of each DEM type's grains, for new grains
  bool origin_given_ = false;
  bool oracle_on_ = false;
  mpm::OracleParams oracle_params_;
  mpm::StressTrainingParams training_;
  double point_radius_ = 0.0;

  // state
  double **state_ = nullptr;
  double **zone_ = nullptr;  // per-atom output: role (0 discrete grain, 1 hybrid grain, 2 point), weight
  std::unique_ptr<mpm::Solver> solver_;
  std::unique_ptr<mpm::Coupling> coupling_;
  std::unique_ptr<mpm::ZoneOracle> oracle_;  // kept across runs: its labels carry the hysteresis
  std::vector<std::pair<mpm::CellIndex, mpm::Zone>> restored_labels_;  // from a restart file, until init
  std::vector<std::pair<mpm::CellIndex, int>> restored_flag_runs_;     // the same, oracle 2's flag counts
  struct MovingMesh {
    std::size_t wall;             // index in the solver's walls
    LAMMPS_NS::TriMesh *mesh;
    Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  // since its distance field was sampled
  };
  std::vector<MovingMesh> moving_meshes_;
  std::vector<double> grain_volume_;
  struct CellKeyHash {
    std::size_t operator()(const CellKey &c) const { return mpm::CellIndexHash()(mpm::CellIndex{c.i, c.j, c.k}); }
  };
  mutable std::unordered_map<CellKey, Label, CellKeyHash> label_cache_;
  std::vector<int> point_index_, grain_index_;
  // The element lists and the zone output hold until the atoms change, which LIGGGHTS does only on
  // re-neighbouring steps (exchange, sort, insertion, deletion, conversions): end_of_step rebuilds them
  // then, not every step.
  bool elements_current_ = false, zone_output_current_ = false;
  LAMMPS_NS::bigint elements_neighbor_call_ = -1;
  int elements_nlocal_ = -1;
  void atoms_may_change() { elements_current_ = zone_output_current_ = false; }
  bool elements_unchanged() const;
  std::vector<unsigned char> candidate_, coupled_;
  LAMMPS_NS::Compute *stress_ = nullptr;
  std::string stress_id_;
  bool conversion_pending_ = false;
  LAMMPS_NS::bigint next_conversion_ = -1;
  long conversions_total_ = 0;
  // last conversion, all ranks: grains homogenized, points created, grains created, points removed,
  // hybrid grains restored
  double last_conversion_[6] = {0, 0, 0, 0, 0, 0};
  std::size_t coupled_last_ = 0, shared_nodes_last_ = 0;
  double coupling_seconds_ = 0.0, mpm_seconds_ = 0.0, conversion_seconds_ = 0.0;
  double coupling_exchange_seconds_ = 0.0;  ///< of coupling_seconds_, in the coupling grid's exchanges
  // all ranks, after the last oracle update: cells discrete, hybrid, continuum, and those oracle 2 relabelled
  double cells_by_label_[4] = {0, 0, 0, 0};
  double vector_cache_[kVectorSize] = {0};
  LAMMPS_NS::bigint vector_step_ = -1;
  double wall_force_[3] = {0, 0, 0};  // this rank's continuum push on the walls, last step [N]
};

}  // namespace liggghts_hybrid
