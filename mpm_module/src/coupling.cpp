#include "mpm/coupling.h"

#include <array>

#include "mpm/kernels.h"

namespace mpm {

Coupling::Coupling(const Solver &solver)
    : kernel_(solver.params().kernel),
      h_(solver.params().h),
      grid_(solver.params().origin, solver.params().h,
            ghost_layer_nodes(solver.params().kernel, solver.params().h, solver.params().migration_margin)),
      exchange_(Decomposition{}) {
  for (int d = 0; d < 3; ++d) origin_[d] = solver.params().origin[d];
}

void Coupling::set_decomposition(const Decomposition &dec) {
  grid_.set_subdomain(dec);
  exchange_.set_decomposition(dec);
}

namespace {
// A grain's stencil weights along each axis (no gradients: the coupling moves momentum only).
template <class K>
struct AxisWeights {
  int base[3];
  std::array<double, K::width> w[3];
  AxisWeights(const double x[3], const double origin[3], double inv_h) {
    std::array<double, K::width> dw;
    for (int d = 0; d < 3; ++d) base[d] = K::stencil((x[d] - origin[d]) * inv_h, w[d], dw);
  }
};
}  // namespace

template <class K>
CouplingSummary Coupling::scatter(const SparseGrid &mpm, const GrainViews &g, const unsigned char *candidate,
                                  unsigned char *coupled) {
  CouplingSummary s;
  const double inv_h = 1.0 / h_;
  constexpr int W = K::width;
  for (std::size_t n = 0; n < g.count; ++n) {
    coupled[n] = 0;
    if (!candidate[n]) continue;
    const AxisWeights<K> st(g.x[n], origin_, inv_h);
    bool covered = true;
    for (int a = 0; a < W && covered; ++a)
      for (int b = 0; b < W && covered; ++b)
        for (int c = 0; c < W && covered; ++c) {
          const int i = st.base[0] + a, j = st.base[1] + b, k = st.base[2] + c;
          const GridNode *node = mpm.find(i, j, k);
          covered = node && node->mass > 0.0;
        }
    if (!covered) continue;
    coupled[n] = 1;
    ++s.coupled_grains;
    const double m = *g.mass[n];
    const double *v = g.v[n];
    for (int a = 0; a < W; ++a)
      for (int b = 0; b < W; ++b) {
        const double mab = m * st.w[0][a] * st.w[1][b];
        for (int c = 0; c < W; ++c) {
          GridNode &node = grid_.touch(st.base[0] + a, st.base[1] + b, st.base[2] + c);
          const double wm = mab * st.w[2][c];
          node.mass += wm;
          node.momentum[0] += wm * v[0];
          node.momentum[1] += wm * v[1];
          node.momentum[2] += wm * v[2];
        }
      }
  }
  return s;
}

CouplingSummary Coupling::grains_to_grid(const SparseGrid &mpm, const GrainViews &g, const unsigned char *candidate,
                                         unsigned char *coupled) {
  grid_.clear();
  return kernel_ == KernelType::QuadraticBSpline ? scatter<QuadraticBSpline>(mpm, g, candidate, coupled)
                                                 : scatter<LinearHat>(mpm, g, candidate, coupled);
}

std::size_t Coupling::constrain(SparseGrid &mpm) {
  std::size_t shared = 0;
  grid_.for_each_node([&](int i, int j, int k, GridNode &dem) {
    if (dem.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    GridNode *m = mpm.in_box(i, j, k) ? const_cast<GridNode *>(mpm.find(i, j, k)) : nullptr;
    for (int d = 0; d < 3; ++d) dem.velocity_old[d] = dem.momentum[d] / dem.mass;
    if (!m || m->mass <= 0.0) {  // cannot happen for a covered grain's node; kept consistent anyway
      for (int d = 0; d < 3; ++d) dem.velocity[d] = dem.velocity_old[d];
      return;
    }
    ++shared;
    const double total = m->mass + dem.mass;
    for (int d = 0; d < 3; ++d) m->velocity[d] = (m->mass * m->velocity[d] + dem.momentum[d]) / total;
  });
  return shared;
}

void Coupling::adopt_velocity(const SparseGrid &mpm) {
  grid_.for_each_node([&](int i, int j, int k, GridNode &dem) {
    if (dem.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    const GridNode *m = mpm.in_box(i, j, k) ? mpm.find(i, j, k) : nullptr;
    if (!m || m->mass <= 0.0) return;
    for (int d = 0; d < 3; ++d) dem.velocity[d] = m->velocity[d];
  });
}

template <class K>
void Coupling::gather(GrainViews &g, const unsigned char *coupled, double position_factor) const {
  const double inv_h = 1.0 / h_;
  constexpr int W = K::width;
  for (std::size_t n = 0; n < g.count; ++n) {
    if (!coupled[n]) continue;
    const AxisWeights<K> st(g.x[n], origin_, inv_h);
    double dv[3] = {0, 0, 0};
    for (int a = 0; a < W; ++a)
      for (int b = 0; b < W; ++b) {
        const double wab = st.w[0][a] * st.w[1][b];
        for (int c = 0; c < W; ++c) {
          const GridNode &node = grid_.at(st.base[0] + a, st.base[1] + b, st.base[2] + c);
          const double wt = wab * st.w[2][c];
          for (int d = 0; d < 3; ++d) dv[d] += wt * (node.velocity[d] - node.velocity_old[d]);
        }
      }
    double *v = g.v[n];
    double *x = g.x[n];
    for (int d = 0; d < 3; ++d) {
      v[d] += dv[d];
      x[d] += position_factor * dv[d];
    }
  }
}

void Coupling::grid_to_grains(GrainViews &g, const unsigned char *coupled, double position_factor) const {
  if (kernel_ == KernelType::QuadraticBSpline)
    gather<QuadraticBSpline>(g, coupled, position_factor);
  else
    gather<LinearHat>(g, coupled, position_factor);
}

}  // namespace mpm
