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
  // Whether a stencil is covered depends on its first node only, and the host keeps its atoms sorted
  // in space: consecutive grains mostly share a stencil, so the last answer is kept.
  int last_base[3] = {0, 0, 0};
  bool have_last = false, last_covered = false;
  for (std::size_t n = 0; n < g.count; ++n) {
    coupled[n] = 0;
    if (!candidate[n]) continue;
    const AxisWeights<K> st(g.x[n], origin_, inv_h);
    const bool same = have_last && st.base[0] == last_base[0] && st.base[1] == last_base[1] && st.base[2] == last_base[2];
    bool covered = same ? last_covered : true;
    if (!same) {
      for (int a = 0; a < W && covered; ++a)
        for (int b = 0; b < W && covered; ++b)
          for (int c = 0; c < W && covered; ++c) {
            const GridNode *node = mpm.find(st.base[0] + a, st.base[1] + b, st.base[2] + c);
            covered = node && node->mass > 0.0;
          }
      for (int d = 0; d < 3; ++d) last_base[d] = st.base[d];
      have_last = true;
      last_covered = covered;
    }
    if (!covered) continue;
    coupled[n] = 1;
    ++s.coupled_grains;
    const double m = *g.mass[n];
    const double *v = g.v[n];
    for (int a = 0; a < W; ++a)
      for (int b = 0; b < W; ++b) {
        const double mab = m * st.w[0][a] * st.w[1][b];
        GridNode *row[W];
        grid_.touch_row<W>(st.base[0] + a, st.base[1] + b, st.base[2], row);
        for (int c = 0; c < W; ++c) {
          GridNode &node = *row[c];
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
        const GridNode *row[W];
        grid_.at_row<W>(st.base[0] + a, st.base[1] + b, st.base[2], row);
        for (int c = 0; c < W; ++c) {
          const GridNode &node = *row[c];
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
