// Stress training of enriched grains: the release criterion and the relaxation of held points.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "mpm/constitutive.h"
#include "mpm/errors.h"
#include "mpm/training.h"
#include "unit_fixtures.h"

using mpm::CellStressTally;
using mpm::Mat3;

namespace {

// A hybrid cell at rest: continuum and grains of equal mass; the continuum carries 600 Pa m^3 of
// pressure x volume. Grains carrying `grain_pressure` of it (stress traces are -3 p, Cauchy sign).
CellStressTally cell(double grain_pressure) {
  CellStressTally t;
  t.point_mass = 0.01;
  t.point_trace = -3.0 * 600.0;
  t.grain_mass = 0.01;
  t.grain_trace = -3.0 * grain_pressure;
  return t;
}

}  // namespace

TEST(StressTraining, GrainsAreTrainedOnceTheyCarryTheirShareOfThePressure) {
  EXPECT_TRUE(mpm::grains_trained(cell(600.0), 0.9));
  EXPECT_TRUE(mpm::grains_trained(cell(540.0 + 1e-9), 0.9));
  EXPECT_FALSE(mpm::grains_trained(cell(539.0), 0.9));
  EXPECT_FALSE(mpm::grains_trained(cell(0.0), 0.9));
  EXPECT_FALSE(mpm::grains_trained(cell(-50.0), 0.9));  // in tension: not carrying anything
  // per unit mass: twice the grain mass needs twice the pressure x volume
  CellStressTally heavy = cell(600.0);
  heavy.grain_mass = 0.02;
  EXPECT_FALSE(mpm::grains_trained(heavy, 0.9));
}

TEST(StressTraining, NothingToTrainToWithoutCompressionOrWithoutGrainsAndPoints) {
  CellStressTally free_surface = cell(0.0);
  free_surface.point_trace = +30.0;  // tension-free continuum, a little tensile round-off
  EXPECT_TRUE(mpm::grains_trained(free_surface, 0.9));
  CellStressTally no_points = cell(0.0);
  no_points.point_mass = 0.0;
  EXPECT_TRUE(mpm::grains_trained(no_points, 0.9));
  CellStressTally no_grains = cell(0.0);
  no_grains.grain_mass = 0.0;
  no_grains.grain_trace = 0.0;
  EXPECT_FALSE(mpm::grains_trained(no_grains, 0.9));  // grains must be made first
}

TEST(StressTraining, ReleaseAfterTheLastPeriodOrWhenTrainingIsOff) {
  mpm::StressTrainingParams p;
  p.max_periods = 3;
  EXPECT_FALSE(mpm::release_cell(cell(0.0), 0, p));
  EXPECT_FALSE(mpm::release_cell(cell(0.0), 2, p));
  EXPECT_TRUE(mpm::release_cell(cell(0.0), 3, p));
  EXPECT_TRUE(mpm::release_cell(cell(600.0), 0, p));
  p.max_periods = 0;
  EXPECT_TRUE(mpm::release_cell(cell(0.0), 0, p));
}

TEST(StressTraining, ParametersAreValidated) {
  mpm::StressTrainingParams p;
  p.max_periods = -1;
  EXPECT_THROW(p.validate(), mpm::ParameterError);
  p.max_periods = 2;
  p.tolerance = 0.0;
  EXPECT_THROW(p.validate(), mpm::ParameterError);
  p.tolerance = 1.2;
  EXPECT_THROW(p.validate(), mpm::ParameterError);
  p.tolerance = 1.0;
  EXPECT_NO_THROW(p.validate());
}

// Hencky elasticity: scaling the logarithmic strain scales the Kirchhoff stress by the same factor,
// keeps the rotation, and keep = 0 leaves a stress-free rotation.
TEST(StressTraining, RelaxationScalesTheHenckyStressAndKeepsTheRotation) {
  const mpm::DruckerPrager law(test_fixtures::granular(5e6, 1500));
  const Mat3 R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Mat3 Q = Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  const Mat3 S = Eigen::Vector3d(0.9990, 0.9994, 0.9985).asDiagonal();
  const Mat3 F = R * Q * S * Q.transpose();  // rotation times a symmetric compression
  const Mat3 tau = law.kirchhoff(F);
  EXPECT_LT((mpm::relaxed_elastic_state(F, 1.0) - F).norm(), 1e-12);
  const Mat3 half = law.kirchhoff(mpm::relaxed_elastic_state(F, 0.5));
  EXPECT_LT((half - 0.5 * tau).norm(), 1e-9 * tau.norm());
  const Mat3 none = mpm::relaxed_elastic_state(F, 0.0);
  EXPECT_LT((none - R).norm(), 1e-12);
  EXPECT_LT(law.kirchhoff(none).norm(), 1e-9 * tau.norm());
}
