// The zone oracle on 1, 2 and 4 ranks (run under mpirun -np N): labels of every cell equal those of a
// serial oracle on rank 0, through two updates (the second one applies hysteresis), with a sloped
// free surface, material points and a shear band all crossing the rank boundaries.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <vector>

#include "mpm/oracle.h"
#include "unit_fixtures.h"

namespace {

constexpr double kD = 0.01;

using Scene = test_fixtures::OracleElements;

// Grains under the slope z < top - 0.3 x, sheared about z = 0.26; points in a block of the core. Only
// the elements inside [lo, hi) are kept: each rank holds its own.
Scene make_scene(double top, const double *lo, const double *hi) {
  Scene s;
  auto mine = [&](double a, double b, double c) {
    return a >= lo[0] && a < hi[0] && b >= lo[1] && b < hi[1] && c >= lo[2] && c < hi[2];
  };
  for (double a = 0.5 * kD; a < 0.32; a += kD)
    for (double b = 0.5 * kD; b < 0.16; b += kD)
      for (double c = 0.5 * kD; c < top - 0.3 * a; c += kD) {
        if (!mine(a, b, c)) continue;
        const bool core = a > 0.1 && a < 0.2 && c > 0.04 && c < 0.1;
        const double vx = 0.5 * std::tanh((c - 0.26) / (2 * kD));
        if (core) {
          s.px.insert(s.px.end(), {a, b, c});
          s.pv.insert(s.pv.end(), {vx, 0.0, 0.0});
          s.pm.push_back(1.3e-3);
          continue;
        }
        s.x.insert(s.x.end(), {a, b, c});
        s.v.insert(s.v.end(), {vx, 0.0, 0.0});
        s.vol.push_back(M_PI / 6 * kD * kD * kD);
        s.m.push_back(2500 * s.vol.back());
      }
  return s;
}

using Labels = std::map<std::tuple<long, long, long>, int>;

Labels run(MPI_Comm comm, const int procgrid[3], double reach, double threshold, long &promoted) {
  const double lo[3] = {0, 0, 0}, hi[3] = {0.32, 0.16, 0.4};
  const bool per[3] = {false, true, false};
  const mpm::Decomposition dec = mpm::make_brick_decomposition(comm, lo, hi, per, procgrid);
  mpm::OracleParams p;
  p.h = 0.04;
  p.refine = 2;
  p.window = 0.03;  // rounds to 3 level-set cells: a 27-node window
  p.depth = 0.04;
  p.half_thickness = 0.01;
  p.shear_threshold = threshold;
  p.shear_persist = 1;      // flagged cells discrete at once, so that their hybrid rim crosses the ranks too
  p.grain_length = kD;
  p.rate_floor = 0.1;
  p.shear_reach = reach;
  mpm::ZoneOracle oracle(p, dec);
  for (double top : {0.39, 0.35}) {
    Scene s = make_scene(top, dec.sublo, dec.subhi);
    auto in = s.input();
    oracle.update(in);
  }
  std::vector<long> local;
  for (const auto &kv : oracle.labels()) {
    const long c[3] = {kv.first.i, kv.first.j, kv.first.k};
    bool owned = true;
    for (int d = 0; d < 3; ++d) {
      const double x = (c[d] + 0.5) * p.h;
      owned = owned && x >= dec.sublo[d] && x < dec.subhi[d];
    }
    if (owned) local.insert(local.end(), {c[0], c[1], c[2], static_cast<long>(kv.second)});
  }
  const long mine = oracle.owned_shear_promoted();
  MPI_Allreduce(&mine, &promoted, 1, MPI_LONG, MPI_SUM, comm);
  const std::vector<long> all = test_fixtures::gather_to_root(comm, local);
  Labels out;
  for (std::size_t k = 0; k < all.size(); k += 4) out[std::make_tuple(all[k], all[k + 1], all[k + 2])] = int(all[k + 3]);
  return out;
}

TEST(ZoneOracleMpi, LabelsDoNotDependOnTheRankCount) {
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int grid[3] = {size, 1, 1};
  if (size == 4) grid[0] = 2, grid[2] = 2;
  // oracle 2's differences over one level-set cell (the default 2 ell) and over two: the wider reach
  // needs ghost nodes two deep
  const double reaches[2] = {0.0, 0.04}, thresholds[2] = {0.3, 0.1};  // the band centre only (xi 0.54 at reach 0)
  for (int r = 0; r < 2; ++r) {
    const double reach = reaches[r];
    long promoted_dist = 0, promoted_ref = 0;
    const Labels dist = run(MPI_COMM_WORLD, grid, reach, thresholds[r], promoted_dist);
    if (rank != 0) continue;
    const int serial[3] = {1, 1, 1};
    const Labels ref = run(MPI_COMM_SELF, serial, reach, thresholds[r], promoted_ref);
    // A cell without a label is discrete (label() of a cell no block reached): compare with that default,
    // over the cells either run labelled.
    auto label = [](const Labels &l, const Labels::key_type &c) {
      auto it = l.find(c);
      return it == l.end() ? 0 : it->second;
    };
    int kinds[3] = {0, 0, 0}, differ = 0;
    for (const auto &kv : ref) {
      ++kinds[kv.second];
      differ += label(dist, kv.first) != kv.second;
    }
    for (const auto &kv : dist) differ += label(ref, kv.first) != kv.second;
    std::printf("np %d, reach %.2f: %zu cells (%d discrete, %d hybrid, %d continuum; %ld by oracle 2), %d differ\n",
                size, reach, ref.size(), kinds[0], kinds[1], kinds[2], promoted_ref, differ);
    EXPECT_EQ(differ, 0);  // every value is computed by one owner from identical data: exact
    EXPECT_EQ(promoted_dist, promoted_ref);
    EXPECT_GT(promoted_ref, 0);  // the band crosses the ranks: oracle 2 must have something to agree on
    for (int k = 0; k < 3; ++k) EXPECT_GT(kinds[k], 5) << "label " << k;
  }
}

}  // namespace
