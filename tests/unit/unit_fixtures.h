// Shared fixtures of the single-rank unit tests: a soft sand-like material and the unit cube on one rank.
#pragma once

#include "mpm/constitutive.h"
#include "mpm/decomposition.h"

namespace test_fixtures {

inline mpm::DruckerPragerParams soft_material() {
  mpm::DruckerPragerParams p;
  p.youngs = 1e5;
  p.poisson = 0.3;
  p.density = 1000;
  p.friction_angle_deg = 30;
  return p;
}

inline mpm::Decomposition unit_cube_one_rank() {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const bool per[3] = {false, false, false};
  return mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
}

}  // namespace test_fixtures
