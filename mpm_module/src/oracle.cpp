#include "mpm/oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mpm/errors.h"

namespace mpm {

namespace {

// The level set's fields in GridNode's 16 slots. The first six are binned and reverse-summed.
// Dense means phi >= phi_T everywhere: a node that a neighbour rank holds as ghost but its owner never
// touched reads as zeros, and so as dilute, as it is missing on the owner.
enum Slot : int {
  kVolume = 0,     // grain volume of the elements nearest to the node
  kMass = 1,       // element mass
  kMomentum = 2,   // 3
  kPoints = 5,     // number of material points
  kPhi = 6,        // packing fraction (1 near a material point)
  kVelocity = 7,   // 3, window average
  kRate = 10,      // gdot
  kXi = 11,        // localization number
  kClosest = 12,   // 3, closest interface point
  kDistance = 15,  // distance to it at dense nodes (the cap where none is known); dilute nodes: 0
};
constexpr int kBinned = 6;
// A level-set cell whose centre is nearer a wall than half its diagonal may be cut by it.
constexpr double kWallReach = 0.8660254037844386;


long floor_div(long a, long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

void OracleParams::validate() const {
  if (!(h > 0.0) || !std::isfinite(h)) throw ParameterError("cell", h, "(0, inf) m");
  if (!(refine >= 1 && refine <= 8)) throw ParameterError("refine", refine, "[1, 8]");
  if (!(window > 0.0) || !std::isfinite(window)) throw ParameterError("window", window, "(0, inf) m");
  if (!(phi_threshold > 0.0 && phi_threshold < 1.0)) throw ParameterError("packing", phi_threshold, "(0, 1)");
  if (!(depth > 0.0) || !std::isfinite(depth)) throw ParameterError("depth", depth, "(0, inf) m");
  if (!(half_thickness > 0.0 && half_thickness < depth))
    throw ParameterError("half_thickness", half_thickness, "(0, depth) m");
  if (!(shear_threshold >= 0.0) || !std::isfinite(shear_threshold))
    throw ParameterError("shear", shear_threshold, "[0, inf)");
  if (shear_threshold > 0.0) {
    if (!(grain_length > 0.0) || !std::isfinite(grain_length)) throw ParameterError("shear_length", grain_length, "(0, inf) m");
    if (!(rate_floor > 0.0) || !std::isfinite(rate_floor)) throw ParameterError("shear_floor", rate_floor, "(0, inf) 1/s");
    if (!(shear_release > 0.0 && shear_release <= 1.0)) throw ParameterError("shear_release", shear_release, "(0, 1]");
  }
  if (!(shear_reach >= 0.0) || !std::isfinite(shear_reach)) throw ParameterError("shear_reach", shear_reach, "[0, inf) m");
  if (shear_persist < 1) throw ParameterError("shear_persist", shear_persist, "[1, inf) updates");
}

namespace {
double level_set_spacing_of(const OracleParams &p) {
  p.validate();
  return p.h / p.refine;
}
// Material points sit about h/ppc apart and drift: each marks the nodes within half a grid cell dense,
// so that a continuum has no holes at any point spacing up to about h.
int point_reach(const OracleParams &p) { return (p.refine + 1) / 2; }
// Oracle 2's differences span a fixed length, not one level-set cell: a second difference over one cell
// reads more of the grains' velocity noise the finer the grid (three times as much on cells of 2 d as on
// 4 d, measured), so one threshold would flag a flowing layer on a fine grid that it leaves alone on a
// coarse one.
int reach_nodes(const OracleParams &p, double hl) {
  const double reach = p.shear_reach > 0.0 ? p.shear_reach : 2.0 * p.grain_length;
  return std::max(1, static_cast<int>(std::lround(reach / hl)));
}
// Discrete cells get a hybrid rim, which needs the labels of the cells next to those a rank queries: one
// more MPM cell of ghost nodes (and one node for an atom just outside its subdomain); oracle 2's
// differences need the nodes within their reach.
int ghost_width(const OracleParams &p, int window_nodes, int reach) {
  const bool shear = p.grain_length > 0.0 && p.rate_floor > 0.0;  // oracle 2 set up, whatever its threshold now
  return std::max({window_nodes + 1, point_reach(p) + 1, 2 * p.refine + 1, shear ? reach : 0});
}
int half_window(const OracleParams &p, double hl) {
  // (2m + 1) hl closest to the requested side
  return std::max(0, static_cast<int>(std::lround((p.window / hl - 1.0) / 2.0)));
}
}  // namespace

double depth_for_a_discrete_layer(double h, int refine, double half_thickness) {
  const double r = refine;
  return half_thickness + (1.0 + (2.0 * r - 1.0) / (2.0 * r)) * h;
}

ZoneOracle::ZoneOracle(const OracleParams &params, const Decomposition &dec)
    : params_(params),
      dec_(dec),
      hl_(level_set_spacing_of(params)),
      ls_origin_{params.origin[0] + 0.5 * hl_, params.origin[1] + 0.5 * hl_, params.origin[2] + 0.5 * hl_},
      window_nodes_(half_window(params, hl_)),
      reach_nodes_(reach_nodes(params, hl_)),
      grid_(ls_origin_, hl_, ghost_width(params, window_nodes_, reach_nodes_)),
      exchange_(dec) {
  grid_.set_subdomain(dec);
}

void ZoneOracle::set_shear_threshold(double threshold) {
  OracleParams p = params_;
  p.shear_threshold = threshold;
  p.validate();
  params_ = p;
}

void ZoneOracle::set_decomposition(const Decomposition &dec) {
  dec_ = dec;
  exchange_.set_decomposition(dec);
  grid_.set_subdomain(dec);
}

Zone ZoneOracle::label(const CellIndex &c) const {
  auto it = labels_.find(c);
  return it == labels_.end() ? Zone::discrete : it->second;
}

bool ZoneOracle::sample(const double *x, double &distance, double &phi, double &localization) const {
  int n[3];
  for (int d = 0; d < 3; ++d) n[d] = static_cast<int>(std::floor((x[d] - params_.origin[d]) / hl_));
  const GridNode *node = grid_.find(n[0], n[1], n[2]);
  if (!node) return false;
  const double *s = node_slots(*node);
  distance = s[kPhi] >= params_.phi_threshold ? s[kDistance] : 0.0;
  phi = s[kPhi];
  localization = s[kXi];
  return true;
}

bool ZoneOracle::cell_centre_owned(const CellIndex &c) const {
  const long idx[3] = {c.i, c.j, c.k};
  for (int d = 0; d < 3; ++d) {
    const double x = params_.origin[d] + (idx[d] + 0.5) * params_.h;
    if (!(x >= dec_.sublo[d] && x < dec_.subhi[d])) return false;
  }
  return true;
}

// As label_cells labels them: every level-set node of the cell in the box.
bool ZoneOracle::cell_in_box(const CellIndex &c) const {
  const long r = params_.refine;
  const long idx[3] = {c.i, c.j, c.k};
  for (int d = 0; d < 3; ++d)
    if (idx[d] * r < grid_.box_lo()[d] || idx[d] * r + r > grid_.box_hi()[d]) return false;
  return true;
}

std::array<long, 3> ZoneOracle::owned_counts() const {
  std::array<long, 3> count = {0, 0, 0};
  for (const auto &kv : labels_)
    if (cell_centre_owned(kv.first)) ++count[static_cast<int>(kv.second)];
  return count;
}

namespace {
// The cells of a per-cell map that `keep` accepts, as a list (restart files), and a map refilled from one.
template <class Value, class Keep>
std::vector<std::pair<CellIndex, Value>> cells_where(const std::unordered_map<CellIndex, Value, CellIndexHash> &map,
                                                      Keep keep) {
  std::vector<std::pair<CellIndex, Value>> out;
  for (const auto &kv : map)
    if (keep(kv.first)) out.emplace_back(kv.first, kv.second);
  return out;
}
template <class Value, class Keep>
void refill(std::unordered_map<CellIndex, Value, CellIndexHash> &map, const std::vector<std::pair<CellIndex, Value>> &from,
            Keep keep) {
  map.clear();
  for (const auto &kv : from)
    if (keep(kv.first)) map.emplace(kv.first, kv.second);
}
}  // namespace

std::vector<std::pair<CellIndex, Zone>> ZoneOracle::owned_labels() const {
  return cells_where(labels_, [this](const CellIndex &c) { return cell_centre_owned(c); });
}

void ZoneOracle::restore_labels(const std::vector<std::pair<CellIndex, Zone>> &labels) {
  refill(labels_, labels, [this](const CellIndex &c) { return cell_in_box(c); });
}

std::vector<std::pair<CellIndex, int>> ZoneOracle::owned_flag_runs() const {
  return cells_where(flag_runs_, [this](const CellIndex &c) { return cell_centre_owned(c); });
}

void ZoneOracle::restore_flag_runs(const std::vector<std::pair<CellIndex, int>> &runs) {
  refill(flag_runs_, runs, [this](const CellIndex &c) { return cell_in_box(c); });
}

void ZoneOracle::update(const OracleInput &in, const std::function<double(const double *)> &wall_distance) {
  bin(in);
  packing_and_velocity(wall_distance);
  if (params_.shear_threshold > 0.0)
    strain_rate_and_localization();
  else
    mean_rate_ = 0.0;
  interface_distance(wall_distance);
  label_cells();
}

// Each element's volume, mass and momentum go to the level-set node of the level-set cell holding it.
void ZoneOracle::bin(const OracleInput &in) {
  grid_.clear();
  auto add = [&](const double *x, const double *v, double m, double volume, double point) {
    int n[3];
    for (int d = 0; d < 3; ++d) n[d] = static_cast<int>(std::floor((x[d] - params_.origin[d]) / hl_));
    if (!grid_.in_box(n[0], n[1], n[2]))
      throw DomainError("zone oracle: an element at (" + std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " +
                        std::to_string(x[2]) + ") lies beyond this rank's level-set box");
    double *s = node_slots(grid_.touch(n[0], n[1], n[2]));
    s[kVolume] += volume;
    s[kMass] += m;
    for (int c = 0; c < 3; ++c) s[kMomentum + c] += m * v[c];
    s[kPoints] += point;
  };
  for (std::size_t i = 0; i < in.grains; ++i) add(in.grain_x[i], in.grain_v[i], *in.grain_mass[i], *in.grain_volume[i], 0.0);
  for (std::size_t i = 0; i < in.points; ++i) add(in.point_x[i], in.point_v[i], *in.point_mass[i], 0.0, 1.0);
  exchange_.reverse_sum_slots(grid_, 0, kBinned);
  exchange_.forward_copy_slots(grid_, 0, kBinned);
}

void ZoneOracle::packing_and_velocity(const std::function<double(const double *)> &wall_distance) {
  const int m = window_nodes_, mp = point_reach(params_), reach = std::max(m, mp) + 1;
  // Owned nodes within reach of a binned node exist from here on (collected first: touch() may grow
  // the block pool under for_each_node).
  std::vector<std::array<int, 3>> binned;
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    const double *s = node_slots(n);
    if (s[kMass] != 0.0 || s[kVolume] != 0.0 || s[kPoints] != 0.0) binned.push_back({i, j, k});
  });
  for (const auto &b : binned)
    for (int a = -reach; a <= reach; ++a)
      for (int c = -reach; c <= reach; ++c)
        for (int e = -reach; e <= reach; ++e)
          if (grid_.owns(b[0] + a, b[1] + c, b[2] + e)) grid_.touch(b[0] + a, b[1] + c, b[2] + e);

  const double window_volume = std::pow((2 * m + 1) * hl_, 3);
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (!grid_.owns(i, j, k)) return;
    double volume = 0.0, mass = 0.0, momentum[3] = {0, 0, 0}, points = 0.0;
    for (int a = -m; a <= m; ++a)
      for (int c = -m; c <= m; ++c)
        for (int e = -m; e <= m; ++e) {
          const GridNode *nb = grid_.find(i + a, j + c, k + e);
          if (!nb) continue;
          const double *t = node_slots(*nb);
          volume += t[kVolume];
          mass += t[kMass];
          for (int d = 0; d < 3; ++d) momentum[d] += t[kMomentum + d];
        }
    for (int a = -mp; a <= mp && points == 0.0; ++a)
      for (int c = -mp; c <= mp; ++c)
        for (int e = -mp; e <= mp; ++e) {
          const GridNode *nb = grid_.find(i + a, j + c, k + e);
          if (nb) points += node_slots(*nb)[kPoints];
        }
    double *s = node_slots(n);
    s[kPhi] = points > 0.0 ? 1.0 : volume / window_volume;
    if (wall_distance) {
      const double x[3] = {ls_origin_[0] + i * hl_, ls_origin_[1] + j * hl_, ls_origin_[2] + k * hl_};
      if (wall_distance(x) < kWallReach * hl_) s[kPhi] = 1.0;  // the wall's side of the material
    }
    for (int d = 0; d < 3; ++d) s[kVelocity + d] = mass > 0.0 ? momentum[d] / mass : 0.0;
  });
  exchange_.forward_copy_slots(grid_, kPhi, 4);
}

void ZoneOracle::strain_rate_and_localization() {
  const double phiT = params_.phi_threshold;
  auto dense = [&](const GridNode *n) { return n && node_slots(*n)[kPhi] >= phiT; };
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (!grid_.owns(i, j, k)) return;
    double *s = node_slots(n);
    s[kRate] = 0.0;
    if (s[kPhi] < phiT) return;
    double L[3][3];  // L[a][b] = dv_a / dx_b, over up to reach_nodes_ cells each way while the material is dense
    for (int b = 0; b < 3; ++b) {
      const double *v_side[2] = {s + kVelocity, s + kVelocity};
      int steps[2] = {0, 0};
      for (int side = 0; side < 2; ++side)
        for (int q = 1; q <= reach_nodes_; ++q) {
          int at[3] = {i, j, k};
          at[b] += side == 0 ? q : -q;
          const GridNode *nb = grid_.find(at[0], at[1], at[2]);
          if (!dense(nb)) break;
          v_side[side] = node_slots(*nb) + kVelocity;
          steps[side] = q;
        }
      const int span = steps[0] + steps[1];
      for (int a = 0; a < 3; ++a) L[a][b] = span > 0 ? (v_side[0][a] - v_side[1][a]) / (span * hl_) : 0.0;
    }
    double D[3][3], tr = L[0][0] + L[1][1] + L[2][2], dd = 0.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        D[a][b] = 0.5 * (L[a][b] + L[b][a]) - (a == b ? tr / 3.0 : 0.0);
        dd += D[a][b] * D[a][b];
      }
    s[kRate] = std::sqrt(0.5 * dd);
  });
  exchange_.forward_copy_slots(grid_, kRate, 1);

  // Mean rate of the dense material: two numbers summed over the ranks, whatever the element count.
  double sums[2] = {0.0, 0.0}, total[2];
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (!grid_.owns(i, j, k) || node_slots(n)[kPhi] < phiT) return;
    sums[0] += node_slots(n)[kRate];
    sums[1] += 1.0;
  });
  MPI_Allreduce(sums, total, 2, MPI_DOUBLE, MPI_SUM, dec_.comm);
  const double mean_rate = total[1] > 0.0 ? total[0] / total[1] : 0.0;
  mean_rate_ = mean_rate;

  const double ell2 = params_.grain_length * params_.grain_length;
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (!grid_.owns(i, j, k)) return;
    double *s = node_slots(n);
    s[kXi] = 0.0;
    if (s[kPhi] < phiT) return;
    double lap = 0.0;
    const int r = reach_nodes_;
    for (int b = 0; b < 3; ++b)
      for (int side = -1; side <= 1; side += 2) {
        const GridNode *far = nullptr;
        for (int q = 1; q <= r; ++q) {
          int at[3] = {i, j, k};
          at[b] += side * q;
          far = grid_.find(at[0], at[1], at[2]);
          if (!dense(far)) break;
        }
        // mirrored across the free surface: the rate's drop there is not a band edge
        if (dense(far)) lap += node_slots(*far)[kRate] - s[kRate];
      }
    lap /= (r * hl_) * (r * hl_);
    s[kXi] = ell2 * std::abs(lap) / std::max(mean_rate, params_.rate_floor);
  });
  exchange_.forward_copy_slots(grid_, kXi, 1);
}

void ZoneOracle::interface_distance(const std::function<double(const double *)> &wall_distance) {
  const double phiT = params_.phi_threshold;
  const double cap = params_.depth + params_.half_thickness + hl_;
  auto position = [&](int i, int j, int k, double *x) {
    x[0] = ls_origin_[0] + i * hl_;
    x[1] = ls_origin_[1] + j * hl_;
    x[2] = ls_origin_[2] + k * hl_;
  };
  // Seeds: the crossing phi = phi_T on each edge from a dense node to a dilute (or missing) neighbour.
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (!grid_.owns(i, j, k)) return;
    double *s = node_slots(n);
    if (s[kPhi] < phiT) {
      s[kDistance] = 0.0;
      return;
    }
    double x[3];
    position(i, j, k, x);
    s[kDistance] = cap;
    for (int b = 0; b < 3; ++b)
      for (int side = -1; side <= 1; side += 2) {
        int q[3] = {i, j, k};
        q[b] += side;
        const GridNode *nb = grid_.find(q[0], q[1], q[2]);
        const double phi_nb = nb ? node_slots(*nb)[kPhi] : 0.0;
        if (phi_nb >= phiT) continue;
        if (wall_distance) {  // beyond a wall is not a free surface
          double xq[3];
          position(q[0], q[1], q[2], xq);
          if (wall_distance(xq) < 0.0) continue;
        }
        const double t = (s[kPhi] - phiT) / (s[kPhi] - phi_nb);
        if (t * hl_ < s[kDistance]) {
          s[kDistance] = t * hl_;
          for (int d = 0; d < 3; ++d) s[kClosest + d] = x[d];
          s[kClosest + b] += side * t * hl_;
        }
      }
  });
  exchange_.forward_copy_slots(grid_, kClosest, 4);

  // Closest-point propagation, Jacobi: each sweep reads the previous sweep's values only, so the result
  // does not depend on the order of nodes or on the decomposition.
  const int sweeps = static_cast<int>(std::ceil(cap / hl_)) + 1;
  struct Update {
    GridNode *node;
    double closest[3], distance;
  };
  std::vector<Update> updates;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    updates.clear();
    grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
      if (!grid_.owns(i, j, k)) return;
      const double *s = node_slots(n);
      if (s[kPhi] < phiT) return;
      double x[3];
      position(i, j, k, x);
      Update u{&n, {s[kClosest], s[kClosest + 1], s[kClosest + 2]}, s[kDistance]};
      bool changed = false;
      for (int a = -1; a <= 1; ++a)
        for (int c = -1; c <= 1; ++c)
          for (int e = -1; e <= 1; ++e) {
            if (!a && !c && !e) continue;
            const GridNode *nb = grid_.find(i + a, j + c, k + e);
            if (!nb) continue;
            const double *t = node_slots(*nb);
            if (t[kPhi] < phiT || t[kDistance] >= cap) continue;  // dilute, or no interface known yet
            const double dx = x[0] - t[kClosest], dy = x[1] - t[kClosest + 1], dz = x[2] - t[kClosest + 2];
            const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (dist < u.distance) {
              u.distance = dist;
              for (int d = 0; d < 3; ++d) u.closest[d] = t[kClosest + d];
              changed = true;
            }
          }
      if (changed) updates.push_back(u);
    });
    for (const Update &u : updates) {
      double *s = node_slots(*u.node);
      for (int d = 0; d < 3; ++d) s[kClosest + d] = u.closest[d];
      s[kDistance] = std::min(u.distance, cap);
    }
    exchange_.forward_copy_slots(grid_, kClosest, 4);
  }

  // Walls as further interfaces: evaluated at every node held (owned or ghost) from the same function.
  if (wall_distance && params_.walls_discrete)
    grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
      double *s = node_slots(n);
      if (s[kPhi] < phiT) return;
      double x[3];
      position(i, j, k, x);
      s[kDistance] = std::min(s[kDistance], std::max(0.0, wall_distance(x)));
    });
}

void ZoneOracle::label_cells() {
  struct Extent {
    double dmin = std::numeric_limits<double>::infinity(), dmax = 0.0;
    int nodes = 0;
    double xi_max = 0.0;  // over the cell's dense nodes
  };
  const long r = params_.refine;
  const double phiT = params_.phi_threshold;
  const bool shear = params_.shear_threshold > 0.0;
  std::unordered_map<CellIndex, Extent, CellIndexHash> cells;
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    const CellIndex c{floor_div(i, r), floor_div(j, r), floor_div(k, r)};
    const long lo[3] = {c.i * r, c.j * r, c.k * r};
    for (int d = 0; d < 3; ++d)
      if (lo[d] < grid_.box_lo()[d] || lo[d] + r > grid_.box_hi()[d]) return;  // cell not wholly in the box
    const double *s = node_slots(n);
    const double dist = s[kPhi] >= phiT ? s[kDistance] : 0.0;
    Extent &e = cells[c];
    e.dmin = std::min(e.dmin, dist);
    e.dmax = std::max(e.dmax, dist);
    ++e.nodes;
    if (shear && s[kPhi] >= phiT) e.xi_max = std::max(e.xi_max, s[kXi]);
  });
  const double lo = params_.depth - params_.half_thickness, hi = params_.depth + params_.half_thickness;
  std::unordered_map<CellIndex, Zone, CellIndexHash> next;
  std::unordered_map<CellIndex, int, CellIndexHash> runs;
  next.reserve(cells.size());
  shear_promoted_owned_ = 0;
  for (const auto &kv : cells) {
    Extent e = kv.second;
    if (e.nodes < r * r * r) e.dmin = 0.0;  // missing nodes are dilute
    Zone z = e.dmax <= lo ? Zone::discrete : (e.dmin >= hi ? Zone::continuum : Zone::hybrid);
    auto old = labels_.find(kv.first);
    const bool was_discrete = old != labels_.end() && old->second == Zone::discrete;
    auto via_hybrid = [&](Zone to) {  // no switch between discrete and continuum in one update
      return old != labels_.end() && to != Zone::hybrid && old->second != Zone::hybrid && old->second != to ? Zone::hybrid : to;
    };
    const Zone by_distance = via_hybrid(z);
    // A band persists; a slip of the layer is flagged for a few updates only, and converting cells during
    // it keeps it going (validation (d)). So a cell goes discrete after shear_persist flags in a row.
    int run = 0;
    if (shear && e.xi_max > params_.shear_threshold) {
      auto before = flag_runs_.find(kv.first);
      run = (before == flag_runs_.end() ? 0 : before->second) + 1;
      runs.emplace(kv.first, std::min(run, params_.shear_persist));
    }
    if (shear && (run >= params_.shear_persist ||
                  (was_discrete && e.xi_max > params_.shear_release * params_.shear_threshold)))
      z = Zone::discrete;
    z = via_hybrid(z);
    if (z != by_distance && cell_centre_owned(kv.first)) ++shear_promoted_owned_;
    next.emplace(kv.first, z);
  }
  flag_runs_.swap(runs);
  // A discrete cell next to a continuum one is grains and continuum meeting uncoupled: the grains fall
  // into the continuum, or it falls through them. Oracle 2's flags are not graded, and neither are the
  // distance's labels when the band 2 delta is no wider than the level-set spacing (at cells of 4d and
  // delta 1d a bed's floor layer went straight to continuum). So every continuum cell next to a discrete
  // one (26 neighbours) is hybrid, and conversion gives it twins. Decided on the labels before this
  // pass, so one pass, and the same on every rank: the ghost layer holds the neighbours of every cell a
  // rank queries. With oracle 2 on, each rim cell counts as one it changed.
  std::vector<CellIndex> rim;
  for (const auto &kv : next) {
    if (kv.second != Zone::continuum) continue;
    const CellIndex &c = kv.first;
    bool touches = false;
    for (long a = -1; a <= 1 && !touches; ++a)
      for (long b = -1; b <= 1 && !touches; ++b)
        for (long d = -1; d <= 1 && !touches; ++d) {
          if (!a && !b && !d) continue;
          auto nb = next.find(CellIndex{c.i + a, c.j + b, c.k + d});
          touches = nb != next.end() && nb->second == Zone::discrete;
        }
    if (touches) rim.push_back(c);
  }
  for (const CellIndex &c : rim) {
    next[c] = Zone::hybrid;
    if (shear && cell_centre_owned(c)) ++shear_promoted_owned_;
  }
  labels_.swap(next);
}

}  // namespace mpm
