/// Zone oracle (method.md sections 5 and 6): labels every MPM cell discrete, hybrid or continuum from where
/// the material is, so that zones move with the flow.
///
/// Oracle 1, distance to the dilute surface. On a level-set grid `refine` times finer than the MPM grid
/// (its nodes at the centres of the level-set cells, refine^3 of them in each MPM cell):
///   1. packing fraction phi = grain volume with centre in a cube of side `window` around the node, over
///      the cube's volume; a node within half a grid cell of a material point is dense (phi = 1): points
///      are h/ppc apart and drift, and a continuum must not read as holes between them;
///   2. interface where phi crosses phi_T, located on grid edges by linear interpolation; distance d >= 0
///      at dense nodes by closest-point propagation (Jacobi sweeps, a ghost exchange each, enough sweeps
///      to reach depth + half_thickness); dilute nodes have d = 0. Walls (if a wall distance is given)
///      are not a dilute surface: nodes within half a level-set diagonal of a wall, or behind it, are
///      dense, and no interface lies on an edge towards a node behind a wall; with walls_discrete the
///      wall is an interface of its own, d = min(d, wall distance);
///   3. an MPM cell is discrete if every node has d <= L - delta, continuum if every node has
///      d >= L + delta, hybrid otherwise (nodes that do not exist count as dilute);
///   4. a cell never goes straight between discrete and continuum: it spends one update as hybrid.
/// Oracle 2, shear localization. With the window-averaged velocity v of all elements, strain rate
/// gdot = sqrt(D':D'/2) from central differences, and its Laplacian (dilute neighbours mirrored, so
/// the free surface is not an edge), both over a fixed reach r (shear_reach, by default 2 ell, in whole
/// level-set cells: over one cell the velocity noise in xi grows as the grid is refined, and one threshold
/// would flag a flowing layer on a fine grid that it leaves alone on a coarse one), the localization number is
///   xi = ell^2 |lap gdot| / max(<gdot>, gdot_floor),
/// dimensionless, ell the grain diameter, <gdot> the mean rate of the dense material (all ranks). A cell
/// with xi > shear_threshold at any dense node is discrete, and a discrete cell stays so while xi at any
/// of its dense nodes exceeds shear_release x shear_threshold (velocity noise and the compaction of new
/// grains must not flip cells each period: every flip is a conversion). With shear_persist N a cell goes
/// discrete only after N updates in a row above the threshold: a band persists, a slip does not.
/// Rim: every cell that would be continuum next to a discrete cell (26 neighbours) is then hybrid, from
/// either oracle: a flagged cell is not graded, nor are the distance's labels where the band 2 delta is
/// no wider than the level-set spacing, and grains must meet the continuum through coupled twins.
/// Why oracle 2's form: normalized by the local rate (method.md's first suggestion) or by any peak
/// within a fixed reach, the number does not decay in a band's exponential tails, where gdot and its
/// Laplacian fall together (for v ~ tanh(z/b) the ratio tends to 4 (ell/b)^2), so whole flows would be
/// flagged. By the mean rate it is the same for any shear
/// rate, zero in uniform shear, ~ 2 (ell/b)^2 gdot_band/<gdot> in a band of half width b, and decays like
/// gdot itself away from it; gdot_floor keeps noise in still material from being flagged.
/// Both are exact under any brick decomposition: every value is computed by the owner of its node from
/// data the exchanges made identical, so labels do not depend on the number of ranks.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mpm/cells.h"
#include "mpm/decomposition.h"
#include "mpm/grid.h"
#include "mpm/views.h"

namespace mpm {

struct OracleParams {
  double origin[3] = {0, 0, 0};  ///< of the MPM grid
  double h = 0.0;                ///< MPM cell size
  int refine = 2;                ///< level-set cells per MPM cell edge
  double window = 0.0;           ///< side of the packing-fraction cube [m]; rounded to an odd number of level-set cells
  double phi_threshold = 0.3;
  double depth = 0.0;            ///< coupling depth L [m]
  double half_thickness = 0.0;   ///< delta [m]; 0 < delta < L
  double shear_threshold = 0.0;  ///< xi above which a cell goes discrete; 0 switches oracle 2 off
  double shear_release = 0.5;    ///< a discrete cell stays discrete while xi > shear_release x shear_threshold
  int shear_persist = 4;         ///< updates in a row with xi > shear_threshold before a cell goes discrete
  double grain_length = 0.0;     ///< ell [m]
  double rate_floor = 0.0;       ///< gdot_floor [1/s]
  double shear_reach = 0.0;      ///< spacing r of oracle 2's differences [m], whole level-set cells (>= 1); 0 = 2 ell
  bool walls_discrete = false;   ///< grains along walls (else the continuum meets the walls)
  void validate() const;         ///< throws ParameterError naming the parameter
};

/// The least coupling depth L that keeps a whole layer of discrete cells under every surface whatever the
/// grid's alignment: the first whole cell beside a surface starts up to one cell h from it and its
/// farthest level-set node lies (2 refine - 1)/(2 refine) of a cell further, so L - delta must reach
/// (1 + (2 refine - 1)/(2 refine)) h.
double depth_for_a_discrete_layer(double h, int refine, double half_thickness);

/// What the oracle reads: grains (centre, velocity, mass in the discrete system, volume of the grain)
/// and material points (centre, velocity, mass).
struct OracleInput {
  std::size_t grains = 0;
  Vec3View grain_x, grain_v;
  ScalarView grain_mass, grain_volume;
  std::size_t points = 0;
  Vec3View point_x, point_v;
  ScalarView point_mass;
};

class ZoneOracle {
 public:
  ZoneOracle(const OracleParams &params, const Decomposition &dec);
  void set_decomposition(const Decomposition &dec);

  /// Collective. Recomputes the labels of every cell within this rank's box (its subdomain plus at least
  /// one MPM cell). wall_distance, if given, is the signed distance from x to the nearest wall (positive
  /// on the material's side); the same function on every rank.
  void update(const OracleInput &in, const std::function<double(const double *)> &wall_distance = nullptr);

  /// Label of MPM cell c from the last update; discrete where it has none.
  Zone label(const CellIndex &c) const;
  /// Interface distance at the level-set node nearest to x (0 dilute, depth + half_thickness + one
  /// level-set cell where no interface is nearer), and the localization number there; false if this rank
  /// holds no such node.
  bool sample(const double *x, double &distance, double &phi, double &localization) const;
  const std::unordered_map<CellIndex, Zone, CellIndexHash> &labels() const { return labels_; }
  const OracleParams &params() const { return params_; }
  /// Oracle 2's threshold from the next update on (0 switches it off, its other parameters kept);
  /// validated as the parameters are (a threshold above 0 needs grain_length and rate_floor).
  void set_shear_threshold(double threshold);
  double mean_rate() const { return mean_rate_; }  ///< <gdot> of the last update (oracle 2)
  /// Cells of each label whose centre lies in this rank's subdomain (each cell counted by one rank).
  std::array<long, 3> owned_counts() const;
  /// Of those, the cells whose label oracle 2 changed at the last update: discrete (or hybrid on the
  /// way from continuum, or as the rim of a discrete cell) where the distance alone would have given
  /// hybrid or continuum (0 with oracle 2 off).
  long owned_shear_promoted() const { return shear_promoted_owned_; }
  /// The labels of those cells, for a restart file.
  std::vector<std::pair<CellIndex, Zone>> owned_labels() const;
  /// Labels of an earlier update (from a restart file, any rank's cells): the next update applies the
  /// hysteresis to them. Keeps the cells wholly within this rank's box; call after set_decomposition.
  void restore_labels(const std::vector<std::pair<CellIndex, Zone>> &labels);
  /// Cells of this rank (as owned_counts) flagged by oracle 2 at the last updates in a row, and how many
  /// (shear_persist counts them), for a restart file; restore_flag_runs as restore_labels.
  std::vector<std::pair<CellIndex, int>> owned_flag_runs() const;
  void restore_flag_runs(const std::vector<std::pair<CellIndex, int>> &runs);

 private:
  void bin(const OracleInput &in);
  void packing_and_velocity(const std::function<double(const double *)> &wall_distance);
  void strain_rate_and_localization();
  void interface_distance(const std::function<double(const double *)> &wall_distance);
  void label_cells();
  bool cell_centre_owned(const CellIndex &c) const;
  bool cell_in_box(const CellIndex &c) const;

  OracleParams params_;
  Decomposition dec_;
  double hl_;
  double ls_origin_[3];
  int window_nodes_;  ///< half width m of the (2m+1)^3 window
  int reach_nodes_;   ///< oracle 2's difference spacing in level-set cells
  double mean_rate_ = 0.0;
  long shear_promoted_owned_ = 0;
  SparseGrid grid_;
  GridExchange exchange_;
  std::unordered_map<CellIndex, Zone, CellIndexHash> labels_;
  std::unordered_map<CellIndex, int, CellIndexHash> flag_runs_;  ///< updates in a row with xi > threshold
};

}  // namespace mpm
