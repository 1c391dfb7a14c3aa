/// DEM-MPM velocity coupling on the MPM background grid (method.md section 3, stages 2 and 5-7).
///
/// Grains are scattered with the same kernel as material points into a second grid of the same
/// geometry. At every owned node where both systems have mass, both take the common velocity
///   v = (m_M v_M + P_D) / (m_M + m_D),
/// which moves momentum between them and conserves the sum exactly. Grains receive the node increments
/// v - P_D/m_D through their stencil (FLIP; translation only). Only grains whose whole stencil carries
/// MPM mass take part; they are "coupled".
///
/// Order inside one step (the caller runs the solver stages around these):
///   solver: particles_to_grid, reverse_exchange, grid_update, apply_boundary_conditions, forward_exchange
///   coupling: grains_to_grid, reverse_exchange, constrain
///   solver: apply_boundary_conditions        (walls act on the common velocity too)
///   coupling: adopt_velocity; solver: forward_exchange; coupling: forward_exchange; grid_to_grains
///   solver: grid_to_particles, return_mapping, advect
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mpm/grid.h"
#include "mpm/solver.h"
#include "mpm/views.h"

namespace mpm {

/// The DEM side as the coupling needs it: centre, velocity, and the mass the discrete system carries
/// (the full grain mass times its weight).
struct GrainViews {
  std::size_t count = 0;
  Vec3View x;
  Vec3View v;
  ScalarView mass;
};

struct CouplingSummary {
  std::size_t coupled_grains = 0;  ///< grains on this rank that took part
  std::size_t shared_nodes = 0;    ///< owned nodes where both systems had mass
};

class Coupling {
 public:
  /// Shares the solver's grid geometry, kernel and decomposition.
  explicit Coupling(const Solver &solver);
  void set_decomposition(const Decomposition &dec);

  /// Scatters mass and momentum of the candidate grains (candidate[i] != 0) whose every stencil node
  /// has MPM mass in `mpm` (ghosts included: call after the solver's forward_exchange). Writes
  /// coupled[i] = 1 for those, 0 for the others.
  CouplingSummary grains_to_grid(const SparseGrid &mpm, const GrainViews &g, const unsigned char *candidate,
                                 unsigned char *coupled);
  void reverse_exchange() { exchange_.reverse_sum(grid_); }
  /// Common velocity at owned nodes with both masses; written into the MPM node's velocity. The DEM
  /// node keeps its own pre-constraint velocity P_D/m_D in velocity_old.
  std::size_t constrain(SparseGrid &mpm);
  /// After the walls have acted on the MPM velocity: the DEM node takes it as its final velocity.
  void adopt_velocity(const SparseGrid &mpm);
  void forward_exchange() { exchange_.forward_copy(grid_); }
  /// v_g += dv = sum_i N_ig (v_i - v_old_i) for the grains grains_to_grid coupled, and
  /// x_g += position_factor dv, so that the step's displacement matches the corrected velocity. `g` must
  /// be that call's grains, not moved since: the call's plan is reused. The factor depends on the
  /// host's integrator: dt for symplectic Euler (x = x^n + dt v^{n+1}); dt/2 for velocity Verlet,
  /// whose displacement is dt (v^n + v^{n+1})/2 (with dt a static coupled grain creeps by dt^2 a/2 per
  /// step).
  void grid_to_grains(GrainViews &g, double position_factor) const;

  const SparseGrid &grid() const { return grid_; }

 private:
  template <class K> CouplingSummary scatter(const SparseGrid &mpm, const GrainViews &g, const unsigned char *candidate,
                                             unsigned char *coupled);
  template <class K> void gather(GrainViews &g, double position_factor) const;
  template <class K> void group_by_stencil(const GrainViews &g, const unsigned char *candidate);

  KernelType kernel_;
  double origin_[3];
  double h_;
  SparseGrid grid_;
  GridExchange exchange_;

  // The step's plan, made by grains_to_grid and read by grid_to_grains (the grains do not move in
  // between): candidate grains in order of their stencil's first node, their weights, and the runs of
  // grains that share a stencil. A run's 27 nodes are read and written once for all its grains,
  // instead of once per grain (about 70 grains share a stencil at cells of 4 d).
  struct Run {
    int base[3];
    std::uint32_t begin, end;  ///< into order_
  };
  std::size_t plan_count_ = 0;
  std::vector<std::uint64_t> order_, sort_scratch_;  ///< (stencil key << 32) | grain index
  std::vector<double> weights_;                       ///< 3 W per grain, indexed by grain
  std::vector<int> bases_;                            ///< 3 per grain
  std::vector<Run> coupled_runs_;
};

/// Sorts keys ascending by their upper 32 bits (LSD radix, 11-bit digits, stable); `scratch` is reused.
void radix_sort_by_upper_word(std::vector<std::uint64_t> &keys, std::vector<std::uint64_t> &scratch);

}  // namespace mpm
