#include "mpm/solver.h"

#include <array>
#include <cmath>
#include <string>

#include "mpm/errors.h"
#include "mpm/kernels.h"

namespace mpm {

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

void SolverParams::validate() const {
  if (!(h > 0) || !std::isfinite(h)) throw ParameterError("grid spacing h", h, "(0, inf) m");
  if (!(flip_fraction >= 0.0 && flip_fraction <= 1.0)) throw ParameterError("flip_fraction", flip_fraction, "[0, 1]");
  if (!(cfl > 0.0 && cfl <= 1.0)) throw ParameterError("cfl", cfl, "(0, 1]");
  if (!(migration_margin >= 0.0)) throw ParameterError("migration_margin", migration_margin, "[0, inf) m");
  if (!(local_damping >= 0.0 && local_damping < 1.0)) throw ParameterError("local_damping", local_damping, "[0, 1)");
}

int ghost_layer_nodes(KernelType kernel, double h, double margin) {
  // A point at most `margin` outside the subdomain touches nodes up to (support + margin) beyond it;
  // the quadratic stencil reaches 1.5 h past the point, the linear one h.
  const double reach = (kernel == KernelType::QuadraticBSpline ? 1.5 : 1.0) * h + margin;
  return static_cast<int>(std::ceil(reach / h)) + 1;
}

Solver::Solver(const SolverParams &params, const DruckerPragerParams &material, const Decomposition &dec)
    : params_(params),
      material_(material),
      dec_(dec),
      grid_(params.origin, params.h, ghost_layer_nodes(params.kernel, params.h, params.migration_margin)),
      exchange_(dec) {
  params_.validate();
  grid_.set_subdomain(dec_);
}

void Solver::set_decomposition(const Decomposition &dec) {
  const std::array<int, 3> lo = grid_.box_lo(), hi = grid_.box_hi();
  dec_ = dec;
  grid_.set_subdomain(dec_);
  exchange_.set_decomposition(dec_);
  if (grid_.box_lo() != lo || grid_.box_hi() != hi) forget_wall_cache();
}

void Solver::forget_wall_cache() {
  wall_cache_block_.clear();
  wall_cache_.clear();
}

unsigned char &Solver::wall_state(int i, int j, int k) {
  if (wall_cache_block_.size() != grid_.box_blocks()) wall_cache_block_.assign(grid_.box_blocks(), -1);
  const std::size_t slot = grid_.box_slot(i, j, k);
  int32_t &block = wall_cache_block_[slot / SparseGrid::kBlockNodes];
  if (block < 0) {
    block = static_cast<int32_t>(wall_cache_.size());
    wall_cache_.emplace_back();
    wall_cache_.back().fill(kWallUnknown);
  }
  return wall_cache_[block][slot % SparseGrid::kBlockNodes];
}

double Solver::stable_time_step(const ParticleViews &p) const {
  double vmax2 = 0.0;
  for (std::size_t i = 0; i < p.count; ++i) {
    const double *v = p.v[i];
    vmax2 = std::max(vmax2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  double global = 0.0;
  MPI_Allreduce(&vmax2, &global, 1, MPI_DOUBLE, MPI_MAX, dec_.comm);
  return params_.cfl * params_.h / (material_.wave_speed() + std::sqrt(global));
}

void Solver::check_time_step(double dt, const ParticleViews &p) const {
  const double dt_max = stable_time_step(p);
  if (dt > dt_max) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "time step %.4g s exceeds the continuum's stable limit %.4g s = cfl %.3g x h %.4g m / "
                  "(wave speed %.4g m/s + max speed)",
                  dt, dt_max, params_.cfl, params_.h, material_.wave_speed());
    throw TimeStepError(dt, dt_max, buf);
  }
}

void Solver::check_point_in_reach(const double x[3]) const {
  for (int d = 0; d < 3; ++d) {
    const double lo = dec_.sublo[d] - params_.migration_margin, hi = dec_.subhi[d] + params_.migration_margin;
    if (!(x[d] >= lo - 1e-12 * std::abs(lo) && x[d] <= hi + 1e-12 * std::abs(hi))) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "material point at (%.6g, %.6g, %.6g) is outside this rank's subdomain plus margin along axis %d "
                    "([%.6g, %.6g]): migrate points before the step, or raise migration_margin",
                    x[0], x[1], x[2], d, lo, hi);
      throw DomainError(buf);
    }
  }
}

namespace {
// One axis of a point's stencil: first node, weights and derivatives per unit length.
template <class K>
struct Axis {
  int base;
  std::array<double, K::width> w, dw;
  double dx0;  // position of the first node minus the point's position
  Axis(double x, double origin, double h, double inv_h) {
    base = K::stencil((x - origin) * inv_h, w, dw);
    for (double &g : dw) g *= inv_h;
    dx0 = origin + base * h - x;
  }
};
}  // namespace

// Scalar loops with per-point constants hoisted: this and g2p are most of the step's cost.
template <class K>
void Solver::p2g(const ParticleViews &p) {
  const double h = params_.h, inv_h = 1.0 / h;
  const double *o = params_.origin;
  const bool apic = params_.transfer == TransferScheme::APIC;
  constexpr int W = K::width;
  for (std::size_t n = 0; n < p.count; ++n) {
    const double *x = p.x[n];
    check_point_in_reach(x);
    const Axis<K> ax(x[0], o[0], h, inv_h), ay(x[1], o[1], h, inv_h), az(x[2], o[2], h, inv_h);
    const double wp = p.w(n);
    const double m = wp * *p.mass[n];
    const double *v = p.v[n];
    const double mv[3] = {m * v[0], m * v[1], m * v[2]};
    double Q[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // m C (row-major)
    if (apic) {
      const double *C = p.C[n];
      for (int e = 0; e < 9; ++e) Q[e] = m * C[e];
    }
    // Internal force f_i = -sum_p w V0 tau grad N_i (Kirchhoff stress on the reference volume).
    double S[9];
    const double *tau = p.tau[n];
    const double vol = wp * *p.volume0[n];
    for (int e = 0; e < 9; ++e) S[e] = vol * tau[e];
    for (int a = 0; a < W; ++a) {
      const double dxa = ax.dx0 + a * h;
      for (int b = 0; b < W; ++b) {
        const double dxb = ay.dx0 + b * h;
        const double wab = ax.w[a] * ay.w[b], gxab = ax.dw[a] * ay.w[b], gyab = ax.w[a] * ay.dw[b];
        // Affine momentum without the z part of dx, completed per node below.
        const double q0 = mv[0] + Q[0] * dxa + Q[1] * dxb, q1 = mv[1] + Q[3] * dxa + Q[4] * dxb,
                     q2 = mv[2] + Q[6] * dxa + Q[7] * dxb;
        GridNode *row[W];
        grid_.touch_row<W>(ax.base + a, ay.base + b, az.base, row);
        for (int c = 0; c < W; ++c) {
          const double dxc = az.dx0 + c * h;
          const double wt = wab * az.w[c];
          const double gx = gxab * az.w[c], gy = gyab * az.w[c], gz = wab * az.dw[c];
          GridNode &node = *row[c];
          node.mass += wt * m;
          node.momentum[0] += wt * (q0 + Q[2] * dxc);
          node.momentum[1] += wt * (q1 + Q[5] * dxc);
          node.momentum[2] += wt * (q2 + Q[8] * dxc);
          node.force[0] -= S[0] * gx + S[1] * gy + S[2] * gz;
          node.force[1] -= S[3] * gx + S[4] * gy + S[5] * gz;
          node.force[2] -= S[6] * gx + S[7] * gy + S[8] * gz;
        }
      }
    }
  }
}

void Solver::particles_to_grid(const ParticleViews &p) {
  grid_.clear();
  if (params_.kernel == KernelType::QuadraticBSpline)
    p2g<QuadraticBSpline>(p);
  else
    p2g<LinearHat>(p);
}

void Solver::grid_update(double dt) {
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (n.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    for (int d = 0; d < 3; ++d) n.velocity_old[d] = n.velocity[d] = n.momentum[d] / n.mass;
  });
  continue_grid_update(dt);
}

void Solver::continue_grid_update(double dt) {
  const double *g = params_.gravity;
  const double damping = params_.local_damping;
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (n.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    for (int d = 0; d < 3; ++d) {
      double f = n.force[d] + n.mass * g[d];
      if (damping > 0.0 && n.velocity[d] != 0.0) f -= damping * std::abs(f) * (n.velocity[d] > 0.0 ? 1.0 : -1.0);
      n.velocity[d] += dt * f / n.mass;
    }
  });
}

void Solver::apply_boundary_conditions() {
  if (walls_.empty()) return;
  const double h = params_.h;
  // A node on the wall surface is constrained; the tolerance absorbs the round-off of sampled or
  // triangulated geometry (a distance of +1e-17 m at a node that lies on the plane).
  const double on_wall = 1e-6 * h;
  bool any_at_rest = false;
  for (const Wall &wall : walls_) any_at_rest |= wall.at_rest();
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (n.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    unsigned char *state = any_at_rest ? &wall_state(i, j, k) : nullptr;
    const Eigen::Vector3d xi(params_.origin[0] + i * h, params_.origin[1] + j * h, params_.origin[2] + k * h);
    bool near_wall_at_rest = false;
    for (const Wall &wall : walls_) {
      const bool at_rest = wall.at_rest();
      if (at_rest && *state == kClearOfWalls) continue;
      Eigen::Vector3d normal;
      if (wall.distance(xi, time_, normal) > on_wall) continue;
      near_wall_at_rest |= at_rest;
      Eigen::Map<Eigen::Vector3d> v(n.velocity);
      const Eigen::Vector3d before = v;
      v = wall.constrain(v, normal);
      wall_impulse_ += n.mass * (v - before);
    }
    if (state && *state == kWallUnknown) *state = near_wall_at_rest ? kNearWall : kClearOfWalls;
  });
}

template <class K>
void Solver::g2p(ParticleViews &p, double dt) {
  const double h = params_.h, inv_h = 1.0 / h;
  const double *o = params_.origin;
  const bool apic = params_.transfer == TransferScheme::APIC;
  const double flip = params_.flip_fraction;
  constexpr int W = K::width;
  // APIC with quadratic B-splines: D_p = h^2/4 I. For the linear kernel the affine matrix is the
  // velocity gradient (D_p is singular for a point on a node).
  constexpr bool quadratic = W == 3;
  const double inv_D = 4.0 / (h * h);
  for (std::size_t n = 0; n < p.count; ++n) {
    const double *x = p.x[n];
    const Axis<K> ax(x[0], o[0], h, inv_h), ay(x[1], o[1], h, inv_h), az(x[2], o[2], h, inv_h);
    // The stencil is a tensor product, so sums over z are taken first per (a, b) row and the x and y
    // factors applied once per row: 9 multiply-adds per node instead of 24, and few live accumulators.
    double vp[3] = {0, 0, 0}, dv[3] = {0, 0, 0}, B[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, G[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int a = 0; a < W; ++a) {
      const double dxa = ax.dx0 + a * h;
      for (int b = 0; b < W; ++b) {
        const double dxb = ay.dx0 + b * h;
        double r[3] = {0, 0, 0}, rd[3] = {0, 0, 0}, rx[3] = {0, 0, 0}, ro[3] = {0, 0, 0};
        const GridNode *row[W];
        grid_.at_row<W>(ax.base + a, ay.base + b, az.base, row);
        for (int c = 0; c < W; ++c) {
          const double wc = az.w[c], dwc = az.dw[c], xc = (az.dx0 + c * h) * wc;
          const GridNode &node = *row[c];
          const double *vi = node.velocity;
          for (int d = 0; d < 3; ++d) {
            r[d] += wc * vi[d];    // sum_c w_c v
            rd[d] += dwc * vi[d];  // sum_c w_c' v
            rx[d] += xc * vi[d];   // sum_c w_c dx_c v
          }
          if (!apic)
            for (int d = 0; d < 3; ++d) ro[d] += wc * node.velocity_old[d];
        }
        const double wab = ax.w[a] * ay.w[b], gxab = ax.dw[a] * ay.w[b], gyab = ax.w[a] * ay.dw[b];
        for (int d = 0; d < 3; ++d) {
          vp[d] += wab * r[d];
          G[3 * d + 0] += gxab * r[d];
          G[3 * d + 1] += gyab * r[d];
          G[3 * d + 2] += wab * rd[d];
        }
        if (apic && quadratic) {
          for (int d = 0; d < 3; ++d) {
            B[3 * d + 0] += wab * dxa * r[d];
            B[3 * d + 1] += wab * dxb * r[d];
            B[3 * d + 2] += wab * rx[d];
          }
        } else if (!apic) {
          for (int d = 0; d < 3; ++d) dv[d] += wab * (r[d] - ro[d]);
        }
      }
    }
    double *v = p.v[n];
    double *C = p.C[n];
    if (apic) {
      for (int d = 0; d < 3; ++d) v[d] = vp[d];
      for (int e = 0; e < 9; ++e) C[e] = quadratic ? inv_D * B[e] : G[e];
    } else {
      for (int d = 0; d < 3; ++d) v[d] = flip * (v[d] + dv[d]) + (1.0 - flip) * vp[d];
      for (int e = 0; e < 9; ++e) C[e] = 0.0;
    }
    // Trial elastic F = (I + dt grad v) F.
    double *F = p.F[n];
    double Fn[9];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        Fn[3 * r + c] = F[3 * r + c] + dt * (G[3 * r + 0] * F[c] + G[3 * r + 1] * F[3 + c] + G[3 * r + 2] * F[6 + c]);
    for (int e = 0; e < 9; ++e) F[e] = Fn[e];
  }
}

void Solver::grid_to_particles(ParticleViews &p, double dt) {
  if (params_.kernel == KernelType::QuadraticBSpline)
    g2p<QuadraticBSpline>(p, dt);
  else
    g2p<LinearHat>(p, dt);
}

void Solver::return_mapping(ParticleViews &p) {
  const bool plastic = params_.plasticity;
  for (std::size_t n = 0; n < p.count; ++n) {
    Eigen::Map<RowMat3> Fm(p.F[n]);
    Mat3 F = Fm;
    if (plastic) {
      double dummy_q = 0.0, dummy_vc = 0.0;
      double &q = p.hardening.valid() ? *p.hardening[n] : dummy_q;
      double &vc = p.volume_correction.valid() ? *p.volume_correction[n] : dummy_vc;
      Mat3 tau;
      material_.project(F, q, vc, &tau);
      Fm = F;
      Eigen::Map<RowMat3>(p.tau[n]) = tau;
    } else {
      Eigen::Map<RowMat3>(p.tau[n]) = material_.kirchhoff(F);
    }
  }
}

void Solver::advect(ParticleViews &p, double dt) {
  for (std::size_t n = 0; n < p.count; ++n) {
    double *x = p.x[n];
    const double *v = p.v[n];
    for (int d = 0; d < 3; ++d) x[d] += dt * v[d];
  }
}

void Solver::step(ParticleViews &p, double dt) {
  particles_to_grid(p);
  reverse_exchange();
  grid_update(dt);
  time_ += dt;  // walls move with the step's end time
  apply_boundary_conditions();
  forward_exchange();
  grid_to_particles(p, dt);
  return_mapping(p);
  advect(p, dt);
}

}  // namespace mpm
