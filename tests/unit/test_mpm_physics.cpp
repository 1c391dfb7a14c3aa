// Physics of mpm_module on its own, against analytic results (one rank; the MPI cases are elsewhere).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mpm/boundary.h"
#include "mpm/seeding.h"
#include "mpm/solver.h"
#include "unit_fixtures.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

mpm::Decomposition box(const double lo[3], const double hi[3], const bool periodic[3]) {
  return mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, periodic);
}

// A standing P-wave in a periodic bar (uniaxial strain): period L / c with c = sqrt((lambda+2mu)/rho).
TEST(MpmPhysics, ElasticWaveSpeedWithinTwoPercent) {
  const double L = 1.0, h = 0.02, thick = 4 * h;
  const double lo[3] = {0, 0, 0}, hi[3] = {L, thick, thick};
  const bool per[3] = {true, true, true};
  auto dec = box(lo, hi, per);
  const mpm::DruckerPragerParams mat = test_fixtures::granular(1e5, 1000);
  mpm::SolverParams sp;
  sp.h = h;
  sp.plasticity = false;
  mpm::Solver solver(sp, mat, dec);
  mpm::ParticleStore store;
  mpm::seed_box(store, dec, sp.origin, h, 2, lo, hi, mat.density);
  const double c = solver.material().wave_speed();
  auto p = store.views();
  const double k = 2 * kPi / L, v0 = 1e-4 * c;
  for (std::size_t i = 0; i < p.count; ++i) p.v[i][0] = v0 * std::sin(k * p.x[i][0]);
  auto amplitude = [&] {
    double a = 0, m = 0;
    for (std::size_t i = 0; i < p.count; ++i) {
      a += *p.mass[i] * p.v[i][0] * std::sin(k * p.x[i][0]);
      m += *p.mass[i] * std::sin(k * p.x[i][0]) * std::sin(k * p.x[i][0]);
    }
    return a / m;
  };
  const double dt = 0.5 * solver.stable_time_step(p);
  const double T_exact = L / c;
  // a(t) = v0 cos(2 pi t / T): zero crossings at T/4 and 3T/4.
  std::vector<double> crossings;
  double t = 0, a_prev = amplitude();
  while (t < 1.2 * T_exact && crossings.size() < 2) {
    solver.step(p, dt);
    t += dt;
    const double a = amplitude();
    if ((a_prev > 0) != (a > 0)) crossings.push_back(t - dt * a / (a - a_prev));
    a_prev = a;
  }
  ASSERT_EQ(crossings.size(), 2u);
  const double T = 2 * (crossings[1] - crossings[0]);
  std::printf("wave: period %.5f s, analytic %.5f s, error %.3f %%\n", T, T_exact, 100 * (T / T_exact - 1));
  EXPECT_NEAR(T / T_exact, 1.0, 0.02);
}

struct SlideResult {
  double acceleration;
  double displacement;       ///< of the centre of mass, over the whole run
  double late_displacement;  ///< over the last 40 % of the run
};

// An elastic block on a floor with Coulomb friction mu, under gravity tilted by theta.
// With geostatic = true the block starts in the equilibrium stress of an infinite layer on the incline
// (sigma_zz, sigma_xz from the weight above, K0 = nu/(1-nu) sideways), so it does not bounce.
SlideResult slide(double theta_deg, double mu, double duration, bool geostatic) {
  const double h = 0.02;
  const double lo[3] = {-0.1, -0.1, -0.1}, hi[3] = {1.5, 0.3, 0.3};
  const bool per[3] = {false, false, false};
  auto dec = box(lo, hi, per);
  const mpm::DruckerPragerParams mat = test_fixtures::granular(2e5, 1000);
  mpm::SolverParams sp;
  sp.h = h;
  sp.plasticity = false;
  const double th = theta_deg * kPi / 180;
  sp.gravity[0] = 9.81 * std::sin(th);
  sp.gravity[2] = -9.81 * std::cos(th);
  mpm::Solver solver(sp, mat, dec);
  mpm::Wall floor;
  floor.geometry = std::make_shared<mpm::HalfSpace>(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1));
  floor.contact = mpm::WallContact::Coulomb;
  floor.friction = mu;
  solver.add_wall(floor);
  mpm::ParticleStore store;
  const double blo[3] = {0.1, 0.0, 0.0}, bhi[3] = {0.3, 0.1, 0.1};
  mpm::seed_box(store, dec, sp.origin, h, 2, blo, bhi, mat.density);
  auto p = store.views();
  if (geostatic) {
    const double K0 = mat.poisson / (1 - mat.poisson);
    for (std::size_t i = 0; i < p.count; ++i) {
      const double depth = bhi[2] - p.x[i][2];
      Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
      sigma(2, 2) = -mat.density * 9.81 * std::cos(th) * depth;
      sigma(0, 0) = sigma(1, 1) = K0 * sigma(2, 2);
      sigma(0, 2) = sigma(2, 0) = mat.density * 9.81 * std::sin(th) * depth;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(p.F[i]) = solver.material().hencky_stretch_from_cauchy(sigma);
    }
    solver.return_mapping(p);  // refreshes tau from F
  }
  const double dt = 0.5 * solver.stable_time_step(p);
  auto xcm = [&] {
    double s = 0, m = 0;
    for (std::size_t i = 0; i < p.count; ++i) {
      s += *p.mass[i] * p.x[i][0];
      m += *p.mass[i];
    }
    return s / m;
  };
  const double x0 = xcm();
  // Fit x(t) = a0 + a1 t + a2 t^2 over the second half (after the block has settled on the floor).
  std::vector<double> ts, xs;
  double t = 0, x_late = 0;
  bool late = false;
  while (t < duration) {
    if (!late && t > 0.6 * duration) {
      late = true;
      x_late = xcm();
    }
    solver.step(p, dt);
    t += dt;
    if (t > 0.3 * duration) {
      ts.push_back(t);
      xs.push_back(xcm());
    }
  }
  Eigen::MatrixXd A(ts.size(), 3);
  Eigen::VectorXd b(ts.size());
  for (std::size_t i = 0; i < ts.size(); ++i) {
    A(i, 0) = 1;
    A(i, 1) = ts[i];
    A(i, 2) = ts[i] * ts[i];
    b(i) = xs[i];
  }
  const Eigen::Vector3d coef = A.colPivHouseholderQr().solve(b);
  return {2 * coef(2), xcm() - x0, xcm() - x_late};
}

TEST(MpmPhysics, BlockSlidesDownAnInclineWithCoulombFriction) {
  const double theta = 30, mu = 0.3;
  const auto r = slide(theta, mu, 0.5, false);
  const double expected = 9.81 * (std::sin(theta * kPi / 180) - mu * std::cos(theta * kPi / 180));
  std::printf("incline: a = %.4f m/s^2, expected %.4f, error %.3f %%\n", r.acceleration, expected,
              100 * (r.acceleration / expected - 1));
  EXPECT_NEAR(r.acceleration / expected, 1.0, 0.02);
}

TEST(MpmPhysics, BlockStaysAtRestWhenFrictionExceedsTanTheta) {
  const double theta = 30, mu = 0.7;  // tan 30 = 0.577
  const auto r = slide(theta, mu, 0.5, true);
  // A frictionless block would have moved 0.5 g sin(theta) t^2 = 0.61 m in 0.5 s. The block settles
  // elastically (shear strain ~6e-3 under the geostatic stress; its free ends are not in equilibrium at
  // the start) and must then be at rest.
  std::printf("incline at rest: displacement %.3e m, over the last 0.2 s %.3e m\n", r.displacement,
              r.late_displacement);
  EXPECT_LT(std::abs(r.displacement), 5e-3 * 0.5 * 9.81 * 0.5 * 0.25);
  EXPECT_LT(std::abs(r.late_displacement), 1e-4 * 0.5 * 9.81 * 0.5 * 0.25);
}

// A layer settled under gravity on a floor, periodic sideways: sigma_zz = -(weight above) / area.
TEST(MpmPhysics, SettledLayerHasHydrostaticVerticalStress) {
  const double h = 0.02, H = 0.3, W = 4 * h;
  const double lo[3] = {0, 0, -0.1}, hi[3] = {W, W, 0.5};
  const bool per[3] = {true, true, false};
  auto dec = box(lo, hi, per);
  const mpm::DruckerPragerParams mat = test_fixtures::granular(5e5, 1500, 30);
  mpm::SolverParams sp;
  sp.h = h;
  sp.origin[2] = 0.0;
  sp.gravity[2] = -9.81;
  sp.local_damping = 0.3;  // the layer starts stress-free: damp the loading waves to reach equilibrium
  mpm::Solver solver(sp, mat, dec);
  mpm::Wall floor;
  floor.geometry = std::make_shared<mpm::HalfSpace>(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1));
  floor.contact = mpm::WallContact::Slip;
  solver.add_wall(floor);
  mpm::ParticleStore store;
  const double blo[3] = {0, 0, 0}, bhi[3] = {W, W, H};
  mpm::seed_box(store, dec, sp.origin, h, 2, blo, bhi, mat.density);
  auto p = store.views();
  const double dt = 0.5 * solver.stable_time_step(p);
  for (double t = 0; t < 0.8; t += dt) solver.step(p, dt);
  // Compare cell by cell in the middle half of the depth. Each point's reference is the weight above
  // it per unit area (its own layer of points counting half). Points of the two layers of a cell
  // alternate about the cell mean by ~3 % (regular 2x2x2 seeding); the cell mean is the stress MPM
  // resolves, so means over one-cell windows are compared.
  int layers = 0;
  for (double zc = 0.25 * H; zc <= 0.75 * H + 1e-9; zc += 0.05 * H) {
    double s = 0, expected = 0;
    int n = 0;
    for (std::size_t i = 0; i < p.count; ++i) {
      if (std::abs(p.x[i][2] - zc) >= 0.5 * h) continue;
      double above = 0;
      for (std::size_t j = 0; j < p.count; ++j) {
        const double dz = p.x[j][2] - p.x[i][2];
        if (dz > 0.1 * h) above += *p.mass[j];
        else if (std::abs(dz) <= 0.1 * h) above += 0.5 * *p.mass[j];
      }
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> tau(p.tau[i]);
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> F(p.F[i]);
      s += tau(2, 2) / F.determinant();
      expected += -above * 9.81 / (W * W);
      ++n;
    }
    if (n == 0) continue;
    EXPECT_NEAR(s / expected, 1.0, 0.02) << "at z = " << zc;
    std::printf("hydrostatic: z %.3f sigma_zz %.1f Pa expected %.1f Pa (%+.2f %%)\n", zc, s / n, expected / n,
                100 * (s / expected - 1));
    ++layers;
  }
  EXPECT_GE(layers, 8);
}

}  // namespace
