#include "mpm/solver.h"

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
  dec_ = dec;
  grid_.set_subdomain(dec_);
  exchange_.set_decomposition(dec_);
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

template <class K>
void Solver::p2g(const ParticleViews &p) {
  const double h = params_.h;
  const bool apic = params_.transfer == TransferScheme::APIC;
  for (std::size_t n = 0; n < p.count; ++n) {
    const double *x = p.x[n];
    check_point_in_reach(x);
    const Stencil3<K> st(x, params_.origin, h);
    const double w = p.w(n);
    const double m = w * *p.mass[n];
    const Eigen::Map<const Eigen::Vector3d> v(p.v[n]);
    const Eigen::Map<const RowMat3> C(p.C[n]);
    // Internal force f_i = -sum_p w V0 tau grad N_i (Kirchhoff stress on the reference volume).
    const RowMat3 stress_vol = (w * *p.volume0[n]) * Eigen::Map<const RowMat3>(p.tau[n]);
    int s = 0;
    for (int a = 0; a < K::width; ++a)
      for (int b = 0; b < K::width; ++b)
        for (int c = 0; c < K::width; ++c, ++s) {
          const int i = st.base[0] + a, j = st.base[1] + b, k = st.base[2] + c;
          GridNode &node = grid_.touch(i, j, k);
          const double wm = st.weight[s] * m;
          Eigen::Vector3d mom = wm * v;
          if (apic) {
            const Eigen::Vector3d dx(params_.origin[0] + i * h - x[0], params_.origin[1] + j * h - x[1],
                                     params_.origin[2] + k * h - x[2]);
            mom += wm * (C * dx);
          }
          const Eigen::Map<const Eigen::Vector3d> g(st.gradient[s].data());
          const Eigen::Vector3d f = -(stress_vol * g);
          node.mass += wm;
          for (int d = 0; d < 3; ++d) {
            node.momentum[d] += mom[d];
            node.force[d] += f[d];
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
  const double *g = params_.gravity;
  const double damping = params_.local_damping;
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (n.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    for (int d = 0; d < 3; ++d) {
      n.velocity_old[d] = n.momentum[d] / n.mass;
      double f = n.force[d] + n.mass * g[d];
      if (damping > 0.0 && n.velocity_old[d] != 0.0)
        f -= damping * std::abs(f) * (n.velocity_old[d] > 0.0 ? 1.0 : -1.0);
      n.velocity[d] = n.velocity_old[d] + dt * f / n.mass;
    }
  });
}

void Solver::apply_boundary_conditions() {
  if (walls_.empty()) return;
  const double h = params_.h;
  // A node on the wall surface is constrained; the tolerance absorbs the round-off of sampled or
  // triangulated geometry (a distance of +1e-17 m at a node that lies on the plane).
  const double on_wall = 1e-6 * h;
  grid_.for_each_node([&](int i, int j, int k, GridNode &n) {
    if (n.mass <= 0.0 || !grid_.owns(i, j, k)) return;
    const Eigen::Vector3d xi(params_.origin[0] + i * h, params_.origin[1] + j * h, params_.origin[2] + k * h);
    for (const Wall &wall : walls_) {
      Eigen::Vector3d normal;
      if (wall.distance(xi, time_, normal) > on_wall) continue;
      Eigen::Map<Eigen::Vector3d> v(n.velocity);
      v = wall.constrain(v, normal);
    }
  });
}

template <class K>
void Solver::g2p(ParticleViews &p, double dt) {
  const double h = params_.h;
  const bool apic = params_.transfer == TransferScheme::APIC;
  const double flip = params_.flip_fraction;
  // APIC with quadratic B-splines: D_p = h^2/4 I. For the linear kernel the affine matrix is the
  // velocity gradient (D_p is singular for a point on a node).
  const bool quadratic = K::width == 3;
  const double inv_D = 4.0 / (h * h);
  for (std::size_t n = 0; n < p.count; ++n) {
    const double *x = p.x[n];
    const Stencil3<K> st(x, params_.origin, h);
    Eigen::Vector3d v_pic = Eigen::Vector3d::Zero(), dv = Eigen::Vector3d::Zero();
    RowMat3 B = RowMat3::Zero(), grad_v = RowMat3::Zero();
    int s = 0;
    for (int a = 0; a < K::width; ++a)
      for (int b = 0; b < K::width; ++b)
        for (int c = 0; c < K::width; ++c, ++s) {
          const int i = st.base[0] + a, j = st.base[1] + b, k = st.base[2] + c;
          const GridNode *node = grid_.find(i, j, k);
          if (!node) continue;  // cannot happen for a node this point wrote to; defensive for hosts
          const Eigen::Map<const Eigen::Vector3d> vi(node->velocity);
          const double wgt = st.weight[s];
          v_pic += wgt * vi;
          if (!apic) dv += wgt * (vi - Eigen::Map<const Eigen::Vector3d>(node->velocity_old));
          const Eigen::Map<const Eigen::Vector3d> g(st.gradient[s].data());
          grad_v += vi * g.transpose();
          if (apic && quadratic) {
            const Eigen::Vector3d dx(params_.origin[0] + i * h - x[0], params_.origin[1] + j * h - x[1],
                                     params_.origin[2] + k * h - x[2]);
            B += wgt * vi * dx.transpose();
          }
        }
    Eigen::Map<Eigen::Vector3d> v(p.v[n]);
    Eigen::Map<RowMat3> C(p.C[n]);
    if (apic) {
      v = v_pic;
      C = quadratic ? RowMat3(inv_D * B) : grad_v;
    } else {
      v = flip * (v + dv) + (1.0 - flip) * v_pic;
      C.setZero();
    }
    Eigen::Map<RowMat3> F(p.F[n]);
    F = (RowMat3::Identity() + dt * grad_v) * F;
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
