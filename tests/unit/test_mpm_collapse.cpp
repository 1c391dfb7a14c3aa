// Quasi-2D Drucker-Prager column collapse against Lube et al. 2005: (L_inf - L0)/L0 = 1.2 a for a <~ 1.8.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mpm/boundary.h"
#include "mpm/seeding.h"
#include "mpm/solver.h"
#include "unit_fixtures.h"

namespace {

struct Collapse {
  double runout;      ///< (L_inf - L0) / L0
  double final_height;
  double final_ke;    ///< kinetic energy per unit mass at the end [J/kg]
};

// Column of length L0 and height a L0 against a slip back wall at x = 0, on a floor with Coulomb
// friction, periodic across a thin slab (plane strain).
Collapse collapse(double a, double phi_deg, double floor_mu) {
  const double L0 = 0.2, H0 = a * L0, h = L0 / 16;
  const double lo[3] = {-0.05, 0.0, -0.05}, hi[3] = {L0 * (1 + 2.2 * a) + 0.1, 3 * h, H0 + 0.05};
  const bool per[3] = {false, true, false};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
  const mpm::DruckerPragerParams mat = test_fixtures::granular(2e5, 1500, phi_deg);
  mpm::SolverParams sp;
  sp.h = h;
  sp.gravity[2] = -9.81;
  mpm::Solver solver(sp, mat, dec);
  mpm::Wall floor, back;
  floor.geometry = std::make_shared<mpm::HalfSpace>(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1));
  floor.contact = mpm::WallContact::Coulomb;
  floor.friction = floor_mu;
  back.geometry = std::make_shared<mpm::HalfSpace>(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0));
  back.contact = mpm::WallContact::Slip;
  solver.add_wall(floor);
  solver.add_wall(back);
  mpm::ParticleStore store;
  const double clo[3] = {0, 0, 0}, chi[3] = {L0, 3 * h, H0};
  mpm::seed_box(store, dec, sp.origin, h, 2, clo, chi, mat.density);
  auto p = store.views();
  const double dt = 0.5 * solver.stable_time_step(p);
  // Flow stops after ~3 sqrt(H0/g) (validation.md); run 6 of them.
  const double t_end = 6.0 * std::sqrt(H0 / 9.81);
  for (double t = 0; t < t_end; t += dt) {
    p = store.views();
    solver.step(p, dt);
  }
  double xmax = 0, zmax = 0, ke = 0, m = 0;
  for (std::size_t i = 0; i < p.count; ++i) {
    xmax = std::max(xmax, p.x[i][0]);
    zmax = std::max(zmax, p.x[i][2]);
    const double *v = p.v[i];
    ke += 0.5 * *p.mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    m += *p.mass[i];
  }
  // The material edge lies half a point spacing beyond the outermost points.
  const double L_inf = xmax + 0.25 * h;
  return {(L_inf - L0) / L0, zmax + 0.25 * h, ke / m};
}

// Klar et al.'s cone (alpha = sqrt(2/3) 2 sin(phi)/(3 - sin(phi))) is fitted to triaxial compression.
// With its deviatoric (non-dilatant) return, plane strain keeps s_yy = 0 at yield, so the in-plane
// friction angle is sin(phi_ps) = sqrt(3) 2 sin(phi)/(3 - sin(phi)): phi = 30 deg acts as 44 deg in
// plane strain. The test wants a sand-like 30 deg in the plane, i.e. sin(phi) = 1.5/(2 sqrt(3) + 0.5).
const double kPhi = std::asin(1.5 / (2 * std::sqrt(3.0) + 0.5)) * 180 / 3.14159265358979323846;  // 22.2 deg
// A floor as rough as the material: mu = tan(30 deg).
const double kFloorMu = std::tan(30.0 * 3.14159265358979323846 / 180);

TEST(MpmCollapse, RunoutWithinLubeBandAtAspectRatioHalf) {
  const auto c = collapse(0.5, kPhi, kFloorMu);
  std::printf("collapse a=0.5: runout %.3f (Lube 1.2 a = %.3f), H_inf/L0 %.3f, final KE %.2e J/kg\n", c.runout,
              1.2 * 0.5, c.final_height / 0.2, c.final_ke);
  EXPECT_LT(c.final_ke, 1e-4);  // at rest
  EXPECT_NEAR(c.runout / (1.2 * 0.5), 1.0, 0.2);
}

TEST(MpmCollapse, RunoutWithinLubeBandAtAspectRatioOne) {
  const auto c = collapse(1.0, kPhi, kFloorMu);
  std::printf("collapse a=1: runout %.3f (Lube 1.2 a = %.3f), H_inf/L0 %.3f, final KE %.2e J/kg\n", c.runout, 1.2,
              c.final_height / 0.2, c.final_ke);
  EXPECT_LT(c.final_ke, 1e-4);
  EXPECT_NEAR(c.runout / 1.2, 1.0, 0.2);
}

}  // namespace
