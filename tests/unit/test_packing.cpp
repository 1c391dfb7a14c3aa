#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mpm/errors.h"
#include "mpm/packing.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Fill {
  std::vector<std::array<double, 3>> centres;
  double packing = 0.0;  // sphere volume of the centres in the box over the box's volume
};

// Spheres of diameter d with centres in a cube of side L (they may stick out), placed one by one until
// one does not fit, as an enrichment fills a cell.
Fill fill_cube(double L, double d, double allowed, const mpm::PackingParams &params, unsigned seed) {
  mpm::SpherePacker packer(d);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo[3] = {0, 0, 0}, hi[3] = {L, L, L};
  Fill f;
  double x[3];
  while (packer.place(0.5 * d, lo, hi, allowed, params, [&] { return u(rng); }, {}, x)) f.centres.push_back({x[0], x[1], x[2]});
  f.packing = f.centres.size() * kPi * d * d * d / 6.0 / (L * L * L);
  return f;
}

}  // namespace

// A dense bed holds 0.55-0.6. Darts alone stop below random sequential adsorption's 0.38 (0.23-0.27
// here: the fill stops at the first grain that misses 30 darts); with the relaxed starts the same cube of
// 6 d fills to 0.51-0.53 (seeds 1-3). Asserted: darts below 0.30, relaxed above 0.48 and 1.7 times the darts'.
TEST(SpherePacker, RelaxedStartsFillPastADenseBedWhereDartsJam) {
  const double d = 1.0, L = 6.0, allowed = 0.01 * d;
  mpm::PackingParams darts;
  darts.relaxed_starts = 0;
  const mpm::PackingParams relaxed;  // the defaults the coupler uses
  double sum_darts = 0.0, sum_relaxed = 0.0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Fill a = fill_cube(L, d, allowed, darts, seed), b = fill_cube(L, d, allowed, relaxed, seed);
    std::printf("seed %u: darts %.3f, relaxed %.3f\n", seed, a.packing, b.packing);
    sum_darts += a.packing;
    sum_relaxed += b.packing;
    // no two centres closer than d - allowed, every centre in the box
    for (std::size_t i = 0; i < b.centres.size(); ++i) {
      for (int e = 0; e < 3; ++e) {
        EXPECT_GE(b.centres[i][e], 0.0);
        EXPECT_LT(b.centres[i][e], L);
      }
      for (std::size_t j = 0; j < i; ++j) {
        double d2 = 0.0;
        for (int e = 0; e < 3; ++e) d2 += std::pow(b.centres[i][e] - b.centres[j][e], 2);
        EXPECT_GE(std::sqrt(d2), d - allowed * (1.0 + 1e-9)) << i << " " << j;
      }
    }
  }
  EXPECT_LT(sum_darts / 3, 0.30);
  EXPECT_GT(sum_relaxed / 3, 0.48);
  EXPECT_GT(sum_relaxed, 1.7 * sum_darts);
}

TEST(SpherePacker, RespectsFixedSpheresAndTheAdmissibleSet) {
  mpm::SpherePacker packer(1.0);
  const double big[3] = {0.5, 0.5, 0.5};
  packer.add(big, 0.45);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  // only the half x > 0.5 is admissible (a wall at x = 0.5 for spheres of radius 0.1 beyond it)
  auto right = [](const double *x, double r) { return x[0] - r >= 0.5; };
  std::vector<std::array<double, 3>> placed;
  double x[3];
  while (placed.size() < 50 && packer.place(0.1, lo, hi, 0.0, mpm::PackingParams{}, [&] { return u(rng); }, right, x)) {
    EXPECT_GE(x[0] - 0.1, 0.5);
    EXPECT_GE(std::sqrt(std::pow(x[0] - 0.5, 2) + std::pow(x[1] - 0.5, 2) + std::pow(x[2] - 0.5, 2)), 0.55 - 1e-12);
    for (const auto &q : placed)
      EXPECT_GE(std::sqrt(std::pow(x[0] - q[0], 2) + std::pow(x[1] - q[1], 2) + std::pow(x[2] - q[2], 2)), 0.2 - 1e-12);
    placed.push_back({x[0], x[1], x[2]});
  }
  EXPECT_GT(placed.size(), 3u);
  mpm::PackingParams bad;
  bad.relaxed_starts = 40;
  EXPECT_THROW(bad.validate(), mpm::ParameterError);
  EXPECT_THROW(mpm::SpherePacker(0.0), mpm::ParameterError);
}
