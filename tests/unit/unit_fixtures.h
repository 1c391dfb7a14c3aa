// Shared fixtures of the unit tests: granular materials and the unit cube on one rank.
#pragma once

#include "mpm/constitutive.h"
#include "mpm/decomposition.h"

namespace test_fixtures {

/// A dry granular continuum: Young's modulus E [Pa], bulk density [kg/m^3], friction angle [deg], Poisson 0.3.
inline mpm::DruckerPragerParams granular(double youngs, double density, double friction_deg = 30.0) {
  mpm::DruckerPragerParams p;
  p.youngs = youngs;
  p.poisson = 0.3;
  p.density = density;
  p.friction_angle_deg = friction_deg;
  return p;
}

inline mpm::DruckerPragerParams soft_material() { return granular(1e5, 1000); }

inline mpm::Decomposition unit_cube_one_rank() {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const bool per[3] = {false, false, false};
  return mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
}

}  // namespace test_fixtures
