// Particle-grid transfers on one rank: conservation of mass, momentum and (APIC) angular momentum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "mpm/errors.h"
#include "mpm/seeding.h"
#include "mpm/solver.h"
#include "unit_fixtures.h"

namespace {

using test_fixtures::soft_material;
mpm::DruckerPragerParams material() { return soft_material(); }
mpm::Decomposition single_rank_box() { return test_fixtures::unit_cube_one_rank(); }

struct Moments {
  double mass = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
};

Moments grid_moments(mpm::Solver &s, bool use_velocity) {
  Moments m;
  const double h = s.params().h;
  s.grid().for_each_node([&](int i, int j, int k, mpm::GridNode &n) {
    if (n.mass <= 0) return;
    const Eigen::Vector3d x(i * h, j * h, k * h);
    const Eigen::Vector3d mom = use_velocity ? Eigen::Vector3d(n.mass * Eigen::Map<Eigen::Vector3d>(n.velocity))
                                             : Eigen::Vector3d(Eigen::Map<Eigen::Vector3d>(n.momentum));
    m.mass += n.mass;
    m.p += mom;
    m.L += x.cross(mom);
  });
  return m;
}

void fill_random(mpm::ParticleStore &store, std::mt19937 &rng, int n) {
  std::uniform_real_distribution<double> pos(0.3, 0.7), vel(-1, 1), mass(0.5, 2);
  for (int i = 0; i < n; ++i) {
    const double x[3] = {pos(rng), pos(rng), pos(rng)}, v[3] = {vel(rng), vel(rng), vel(rng)};
    store.add(x, v, mass(rng), 1e-4);
  }
}

// Elastic states F = scale I + a uniform random perturbation in [-amplitude, amplitude] per entry.
void strain_randomly(mpm::ParticleViews &p, std::mt19937 &rng, double scale, double amplitude) {
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (std::size_t i = 0; i < p.count; ++i)
    for (int e = 0; e < 9; ++e) p.F[i][e] = (e % 4 == 0 ? scale : 0.0) + u(rng);
}

class TransferTest : public ::testing::TestWithParam<mpm::KernelType> {};

// P2G conserves mass and linear momentum; G2P then P2G again keeps the grid's momentum (and, for
// APIC with quadratic B-splines, its angular momentum) to round-off.
TEST_P(TransferTest, RoundTripConservesMomenta) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  sp.kernel = GetParam();
  sp.plasticity = false;
  mpm::Solver solver(sp, material(), single_rank_box());
  mpm::ParticleStore store;
  std::mt19937 rng(21);
  fill_random(store, rng, 500);
  auto p = store.views();
  double mass = 0;
  Eigen::Vector3d mom = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < p.count; ++i) {
    mass += *p.mass[i];
    mom += *p.mass[i] * Eigen::Map<Eigen::Vector3d>(p.v[i]);
  }
  solver.particles_to_grid(p);
  const Moments g1 = grid_moments(solver, false);
  EXPECT_NEAR(g1.mass, mass, 1e-13 * mass);
  EXPECT_LT((g1.p - mom).norm(), 1e-12 * mom.norm());

  solver.grid_update(0.0);  // velocity = momentum / mass, no force applied with dt = 0
  solver.grid_to_particles(p, 0.0);
  solver.particles_to_grid(p);
  const Moments g2 = grid_moments(solver, false);
  EXPECT_LT((g2.p - g1.p).norm(), 1e-12 * g1.p.norm());
  if (GetParam() == mpm::KernelType::QuadraticBSpline) {
    EXPECT_LT((g2.L - g1.L).norm(), 1e-12 * g1.L.norm());
  }
}

// The host's order of its points cannot change the transfers' result (a host such as LIGGGHTS re-sorts
// its atoms). The same 4000 random points (velocities, affine matrices, stresses) in reversed
// order give every node the same mass, momentum and force, and every point the same velocity, affine
// matrix and F after a step, to 1e-12 of their scale.
TEST_P(TransferTest, ResultDoesNotDependOnPointOrder) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  sp.kernel = GetParam();
  sp.gravity[2] = -9.81;
  std::mt19937 rng(21);
  mpm::ParticleStore forward, reversed;
  fill_random(forward, rng, 4000);
  mpm::ParticleViews pf = forward.views();
  strain_randomly(pf, rng, 1.0, 0.01);
  std::uniform_real_distribution<double> grad(-5, 5);
  for (std::size_t i = 0; i < pf.count; ++i)
    for (int e = 0; e < 9; ++e) pf.C[i][e] = grad(rng);
  for (std::size_t i = pf.count; i-- > 0;) {
    const std::size_t j = reversed.add(pf.x[i], pf.v[i], *pf.mass[i], *pf.volume0[i]);
    mpm::ParticleViews pr = reversed.views();
    for (int e = 0; e < 9; ++e) {
      pr.C[j][e] = pf.C[i][e];
      pr.F[j][e] = pf.F[i][e];
    }
  }
  mpm::ParticleViews pr = reversed.views();
  mpm::Solver a(sp, material(), single_rank_box()), b(sp, material(), single_rank_box());
  a.return_mapping(pf);
  b.return_mapping(pr);
  a.particles_to_grid(pf);
  b.particles_to_grid(pr);
  double mass_scale = 0.0, momentum_scale = 0.0, force_scale = 0.0;
  a.grid().for_each_node([&](int, int, int, mpm::GridNode &n) {
    mass_scale = std::max(mass_scale, n.mass);
    for (int d = 0; d < 3; ++d) {
      momentum_scale = std::max(momentum_scale, std::abs(n.momentum[d]));
      force_scale = std::max(force_scale, std::abs(n.force[d]));
    }
  });
  ASSERT_GT(force_scale, 0.0);
  std::size_t compared = 0;
  a.grid().for_each_node([&](int i, int j, int k, mpm::GridNode &n) {
    if (n.mass <= 0.0) return;
    const mpm::GridNode *m = b.grid().find(i, j, k);
    ASSERT_NE(m, nullptr);
    EXPECT_NEAR(n.mass, m->mass, 1e-12 * mass_scale);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(n.momentum[d], m->momentum[d], 1e-12 * momentum_scale);
      EXPECT_NEAR(n.force[d], m->force[d], 1e-12 * force_scale);
    }
    ++compared;
  });
  EXPECT_GT(compared, 500u);
  const double dt = 1e-4;
  for (mpm::Solver *s : {&a, &b}) {
    s->reverse_exchange();
    s->grid_update(dt);
    s->forward_exchange();
  }
  a.grid_to_particles(pf, dt);
  b.grid_to_particles(pr, dt);
  const std::size_t n = pf.count;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = n - 1 - i;
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(pf.v[i][d], pr.v[j][d], 1e-12);
    for (int e = 0; e < 9; ++e) {
      EXPECT_NEAR(pf.C[i][e] * sp.h, pr.C[j][e] * sp.h, 1e-12);
      EXPECT_NEAR(pf.F[i][e], pr.F[j][e], 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, TransferTest,
                         ::testing::Values(mpm::KernelType::QuadraticBSpline, mpm::KernelType::Linear));

// PIC/FLIP: PIC (flip 0) hands the grid's momentum back to the points exactly; FLIP (flip 1) with no
// velocity change on the grid leaves every point's velocity as it was.
// An elastic PIC/FLIP solver on the unit cube and 400 points with random velocities (the same for every
// call).
mpm::SolverParams picflip_params(double flip, bool grid_advection) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  sp.transfer = mpm::TransferScheme::PicFlip;
  sp.flip_fraction = flip;
  sp.advect_with_grid_velocity = grid_advection;
  sp.plasticity = false;
  return sp;
}
void fill_random_400(mpm::ParticleStore &store) {
  std::mt19937 rng(8);
  fill_random(store, rng, 400);
}

TEST(Transfers, PicFlipBlendLimits) {
  for (double flip : {0.0, 1.0}) {
    mpm::Solver solver(picflip_params(flip, false), material(), single_rank_box());
    mpm::ParticleStore store;
    fill_random_400(store);
    auto p = store.views();
    std::vector<double> v0(p.v[0], p.v[0] + 3 * p.count);
    solver.particles_to_grid(p);
    const Moments g = grid_moments(solver, false);
    solver.grid_update(0.0);
    solver.grid_to_particles(p, 0.0);
    Eigen::Vector3d mom = Eigen::Vector3d::Zero();
    double max_change = 0;
    for (std::size_t i = 0; i < p.count; ++i) {
      mom += *p.mass[i] * Eigen::Map<Eigen::Vector3d>(p.v[i]);
      for (int d = 0; d < 3; ++d) max_change = std::max(max_change, std::abs(p.v[i][d] - v0[3 * i + d]));
    }
    if (flip == 0.0) {
      EXPECT_LT((mom - g.p).norm(), 1e-12 * g.p.norm());
      EXPECT_GT(max_change, 0.1);  // PIC smooths random velocities
    } else {
      EXPECT_LT(max_change, 1e-14);
    }
  }
}

// advect_with_grid_velocity: the points move by dt times the grid's velocity at them (what PIC would give
// them), and keep their own FLIP velocity for the next transfer.
TEST(Transfers, GridAdvectionMovesPointsWithTheGridVelocity) {
  auto run = [](double flip, bool grid_advection, std::vector<double> &x, std::vector<double> &v) {
    mpm::Solver solver(picflip_params(flip, grid_advection), material(), single_rank_box());
    mpm::ParticleStore store;
    fill_random_400(store);
    auto p = store.views();
    solver.step(p, 1e-3);
    x.assign(p.x[0], p.x[0] + 3 * p.count);
    v.assign(p.v[0], p.v[0] + 3 * p.count);
  };
  std::vector<double> x_pic, v_pic, x_flip, v_flip, x_grid, v_grid;
  run(0.0, false, x_pic, v_pic);
  run(1.0, false, x_flip, v_flip);
  run(1.0, true, x_grid, v_grid);
  double dx_grid = 0, dv_grid = 0, dx_flip = 0;
  for (std::size_t i = 0; i < x_pic.size(); ++i) {
    dx_grid = std::max(dx_grid, std::abs(x_grid[i] - x_pic[i]));
    dv_grid = std::max(dv_grid, std::abs(v_grid[i] - v_flip[i]));
    dx_flip = std::max(dx_flip, std::abs(x_flip[i] - x_pic[i]));
  }
  EXPECT_LT(dx_grid, 1e-15);   // positions as PIC's
  EXPECT_LT(dv_grid, 1e-15);   // velocities as FLIP's
  EXPECT_GT(dx_flip, 1e-4);    // random velocities: FLIP's own positions differ (1e-3 s at up to 1 m/s)
}

// Why the option exists: each APIC round trip smooths a velocity field that varies on the scale of a
// cell, so its loss grows with the number of continuum steps, whatever their length. A shear field of
// wavelength 4 h in a material too soft to matter over the run: after 1000 round trips APIC has lost most
// of its kinetic energy; FLIP with grid advection keeps it.
TEST(Transfers, CellScaleShearSurvivesManyRoundTripsOnlyWithFlip) {
  auto kinetic_energy_kept = [](mpm::TransferScheme scheme) {
    mpm::SolverParams sp;
    sp.h = 0.05;
    sp.transfer = scheme;
    if (scheme == mpm::TransferScheme::PicFlip) {
      sp.flip_fraction = 1.0;
      sp.advect_with_grid_velocity = true;
    }
    sp.plasticity = false;
    // E = 1 Pa: the shear wave's period (4 h / c_s, about 10 s) is 100 times the run
    mpm::Solver solver(sp, test_fixtures::granular(1.0, 1000), single_rank_box());
    mpm::ParticleStore store;
    const double lo[3] = {0.4, 0.4, 0.2}, hi[3] = {0.6, 0.6, 0.8};  // 3 wavelengths across a column of 4 x 4 cells
    mpm::seed_box(store, single_rank_box(), sp.origin, sp.h, 2, lo, hi, 1000);
    auto p = store.views();
    const double pi = std::acos(-1.0), wavelength = 4 * sp.h;
    auto energy = [&] {
      double e = 0;
      for (std::size_t i = 0; i < p.count; ++i) e += 0.5 * *p.mass[i] * Eigen::Map<Eigen::Vector3d>(p.v[i]).squaredNorm();
      return e;
    };
    for (std::size_t i = 0; i < p.count; ++i) p.v[i][0] = 0.01 * std::sin(2 * pi * p.x[i][2] / wavelength);
    const double e0 = energy();
    for (int step = 0; step < 1000; ++step) solver.step(p, 1e-4);
    return energy() / e0;
  };
  const double apic = kinetic_energy_kept(mpm::TransferScheme::APIC);
  const double flip_grid = kinetic_energy_kept(mpm::TransferScheme::PicFlip);
  EXPECT_LT(apic, 0.5) << "APIC kept " << apic;
  EXPECT_GT(flip_grid, 0.99) << "FLIP with grid advection kept " << flip_grid;
}

TEST(Transfers, GridAdvectionNeedsPicFlipAndAPrecedingGather) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  sp.advect_with_grid_velocity = true;
  EXPECT_THROW(mpm::Solver(sp, material(), single_rank_box()), mpm::ParameterError);  // APIC
  sp.transfer = mpm::TransferScheme::PicFlip;
  mpm::Solver solver(sp, material(), single_rank_box());
  mpm::ParticleStore store;
  std::mt19937 rng(3);
  fill_random(store, rng, 10);
  auto p = store.views();
  EXPECT_THROW(solver.advect(p, 1e-3), std::logic_error);
  solver.particles_to_grid(p);
  solver.grid_update(1e-3);
  solver.grid_to_particles(p, 1e-3);
  EXPECT_NO_THROW(solver.advect(p, 1e-3));
  EXPECT_THROW(solver.advect(p, 1e-3), std::logic_error);  // a second advect would reuse stale velocities
}

// Internal forces are equal and opposite: they sum to zero on the grid for any stress state.
TEST(Transfers, InternalForcesSumToZero) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  mpm::Solver solver(sp, material(), single_rank_box());
  mpm::ParticleStore store;
  std::mt19937 rng(4);
  fill_random(store, rng, 300);
  auto p = store.views();
  strain_randomly(p, rng, 0.99, 0.02);
  solver.return_mapping(p);
  solver.particles_to_grid(p);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  double fmax = 0;
  solver.grid().for_each_node([&](int, int, int, mpm::GridNode &n) {
    f += Eigen::Map<Eigen::Vector3d>(n.force);
    fmax = std::max(fmax, Eigen::Map<Eigen::Vector3d>(n.force).norm());
  });
  EXPECT_GT(fmax, 0.0);
  EXPECT_LT(f.norm(), 1e-12 * fmax * p.count);
}

TEST(Solver, RejectsATimeStepAboveTheStableLimit) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  mpm::Solver solver(sp, material(), single_rank_box());
  mpm::ParticleStore store;
  const double x[3] = {0.5, 0.5, 0.5}, v[3] = {0, 0, 0};
  store.add(x, v, 1.0, 1e-3);
  const auto p = store.views();
  const double dt_max = solver.stable_time_step(p);
  // c = sqrt((lambda + 2 mu)/rho) for E = 1e5, nu = 0.3, rho = 1000: 11.6 m/s; dt_max = 0.3 h / c.
  EXPECT_NEAR(dt_max, 0.3 * 0.05 / std::sqrt(1e5 * 0.7 / (1.3 * 0.4) / 1000), 1e-12);
  EXPECT_NO_THROW(solver.check_time_step(0.99 * dt_max, p));
  EXPECT_THROW(solver.check_time_step(1.01 * dt_max, p), mpm::TimeStepError);
}

TEST(Solver, PointOutsideItsSubdomainIsAnError) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  mpm::Solver solver(sp, material(), single_rank_box());
  mpm::ParticleStore store;
  const double x[3] = {1.2, 0.5, 0.5}, v[3] = {0, 0, 0};
  store.add(x, v, 1.0, 1e-3);
  EXPECT_THROW(solver.particles_to_grid(store.views()), mpm::DomainError);
}

}  // namespace

namespace {

// Seeding keeps only sub-cell centres inside the box, aligned with the lattice or not.
TEST(Seeding, PointsLieInsideTheBox) {
  const auto dec = single_rank_box();
  const double origin[3] = {0, 0, 0};
  const double h = 0.03, ds = h / 2;
  const double lo[3] = {0.25, 0.1, 0.2}, hi[3] = {0.55, 0.4, 0.5};  // 0.25 is not a multiple of ds
  mpm::ParticleStore store;
  const auto r = mpm::seed_box(store, dec, origin, h, 2, lo, hi, 1000.0);
  auto p = store.views();
  for (std::size_t i = 0; i < p.count; ++i)
    for (int d = 0; d < 3; ++d) {
      EXPECT_GE(p.x[i][d], lo[d]);
      EXPECT_LT(p.x[i][d], hi[d]);
    }
  // 0.3 m / 0.015 m = 20 centres per axis.
  EXPECT_EQ(r.local, 20u * 20u * 20u);
  EXPECT_DOUBLE_EQ(r.volume_each, ds * ds * ds);
}

}  // namespace

namespace {

// A fully periodic box on one rank: the ghost exchange wraps onto the rank itself. Points of random
// velocity and a stressed state straddle every face; total momentum is conserved to round-off
// (1e-12 of its scale) over 50 steps, with the wrap applied to positions as the host does, and with the
// decomposition re-set every 10 steps as the LIGGGHTS adapter does at every re-neighbour step.
TEST(Solver, PeriodicBoxConservesMomentum) {
  const double lo[3] = {0, 0, 0}, hi[3] = {0.2, 0.2, 0.2};
  const bool per[3] = {true, true, true};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
  mpm::SolverParams sp;
  sp.h = 0.02;
  sp.migration_margin = 0.01;
  mpm::Solver solver(sp, material(), dec);
  mpm::ParticleStore store;
  const double blo[3] = {0, 0, 0}, bhi[3] = {0.2, 0.2, 0.2};
  mpm::seed_box(store, dec, sp.origin, sp.h, 2, blo, bhi, 1000.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> vel(-0.2, 0.2), strain(-0.01, 0.01);
  auto p = store.views();
  for (std::size_t i = 0; i < p.count; ++i)
    for (int d = 0; d < 3; ++d) {
      p.v[i][d] = vel(rng);
      p.F[i][4 * d] += strain(rng);
    }
  solver.return_mapping(p);
  auto momentum = [&] {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < p.count; ++i) m += *p.mass[i] * mpm::vec3(p.v, i);
    return m;
  };
  const Eigen::Vector3d before = momentum();
  const double scale = 1000.0 * 0.008 * 0.2;
  for (int step = 0; step < 50; ++step) {
    if (step % 10 == 5) solver.set_decomposition(dec);
    solver.step(p, 1e-4);
    for (std::size_t i = 0; i < p.count; ++i)
      for (int d = 0; d < 3; ++d) p.x[i][d] -= 0.2 * std::floor(p.x[i][d] / 0.2);
  }
  EXPECT_LT((momentum() - before).norm(), 1e-12 * scale) << (momentum() - before).transpose();
}

}  // namespace

namespace {

// Sub-cycling: three host steps of dt on the grid of one particles_to_grid, then grid_to_particles with
// 3 dt, make the same continuum step as one grid_update of 3 dt (velocity, affine matrix, elastic F and
// position of every point to 1e-12 of their scale), under gravity and with stressed points.
TEST(Solver, SubcycledGridUpdateMatchesOneLongStep) {
  mpm::SolverParams sp;
  sp.h = 0.05;
  sp.gravity[2] = -9.81;
  const double dt = 2e-4;
  auto run = [&](int substeps, double step_dt) {
    mpm::Solver solver(sp, material(), single_rank_box());
    mpm::ParticleStore store;
    std::mt19937 rng(7);
    fill_random(store, rng, 200);
    auto p = store.views();
    strain_randomly(p, rng, 1.0, 0.01);
    solver.return_mapping(p);
    solver.particles_to_grid(p);
    solver.reverse_exchange();
    solver.grid_update(step_dt);
    for (int s = 1; s < substeps; ++s) solver.continue_grid_update(step_dt);
    solver.forward_exchange();
    solver.grid_to_particles(p, substeps * step_dt);
    solver.return_mapping(p);
    solver.advect(p, substeps * step_dt);
    std::vector<double> out;
    for (std::size_t i = 0; i < p.count; ++i) {
      for (int d = 0; d < 3; ++d) out.push_back(p.v[i][d]);
      for (int e = 0; e < 9; ++e) out.push_back(p.C[i][e] * sp.h);
      for (int e = 0; e < 9; ++e) out.push_back(p.F[i][e]);
      for (int d = 0; d < 3; ++d) out.push_back(p.x[i][d]);
    }
    return out;
  };
  const std::vector<double> sub = run(3, dt), whole = run(1, 3 * dt), short_step = run(1, dt);
  ASSERT_EQ(sub.size(), whole.size());
  double worst = 0.0, apart = 0.0;
  for (std::size_t i = 0; i < sub.size(); ++i) {
    worst = std::max(worst, std::abs(sub[i] - whole[i]));
    apart = std::max(apart, std::abs(short_step[i] - whole[i]));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(apart, 1e-6);  // the comparison can fail: one step of dt is not the step of 3 dt
}

}  // namespace

// mu(I): each point's cone comes from its own velocity gradient (C, after g2p) and the pressure of its
// last stress; PIC/FLIP, which leaves C at zero, is refused.
TEST(Solver, InertialConeReadsEachPointsRateAndPressure) {
  mpm::DruckerPragerParams m = material();
  m.friction_angle_deg = mpm::friction_angle_for_plane_shear_deg(0.36);
  m.inertial = true;
  m.mu_limit = 0.6;
  m.inertial_i0 = 0.3;
  m.grain_diameter = 0.003;
  m.grain_density = 2500;
  mpm::SolverParams sp;
  sp.h = 0.05;
  mpm::Solver solver(sp, m, single_rank_box());
  mpm::ParticleStore store;
  const double x[3] = {0.5, 0.5, 0.5}, v[3] = {0, 0, 0};
  store.add(x, v, 1.0, 1e-3);
  store.add(x, v, 1.0, 1e-3);
  auto p = store.views();
  const double gdot = 40.0, pressure = 900.0;
  double *C = p.C[1], *tau = p.tau[1];
  C[1] = gdot;  // simple shear dv_x/dy, plus a spin and a dilation that carry no shear rate
  C[0] = C[4] = C[8] = 5.0;
  C[5] = 3.0;
  C[7] = -3.0;
  for (int d = 0; d < 3; ++d) tau[4 * d] = -pressure;
  const mpm::DruckerPrager &law = solver.material();
  EXPECT_NEAR(solver.cone_alpha(p, 0, 0.0), law.alpha_at_rate(0.0, 0.0), 1e-14);  // no stress: mu_limit
  EXPECT_NEAR(solver.cone_alpha(p, 1, 0.0), law.alpha_at_rate(gdot, pressure), 1e-14);
  EXPECT_GT(law.inertial_friction(gdot, pressure), 0.37);
  EXPECT_LT(law.inertial_friction(gdot, pressure), 0.59);
  sp.transfer = mpm::TransferScheme::PicFlip;
  EXPECT_THROW(mpm::Solver(sp, m, single_rank_box()), mpm::ParameterError);
}
