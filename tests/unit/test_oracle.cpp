// Zone oracle on one rank: the distance field of known geometries, labels from it, hysteresis, material
// points as dense material, and a shear band found in a prescribed velocity field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "mpm/errors.h"
#include "mpm/oracle.h"
#include "unit_fixtures.h"

namespace {

constexpr double kD = 0.01;   // grain diameter
constexpr double kH = 0.04;   // MPM cell (4 d)
constexpr double kHl = 0.02;  // level-set spacing (refine 2)

// The oracle's label of the cell holding x, as a conversion reads it.
template <class Point>
mpm::Zone label_at(const mpm::ZoneOracle &oracle, const Point &x) {
  const double p[3] = {x[0], x[1], x[2]};
  return oracle.label(mpm::cell_of(p, oracle.params().origin, oracle.params().h));
}

// Grains on a simple cubic lattice of spacing d (packing pi/6), sites at (a + 1/2) d.
struct Elements : test_fixtures::OracleElements {
  void grain(double a, double b, double c, const double *vel = nullptr) {
    x.insert(x.end(), {a, b, c});
    v.insert(v.end(), {vel ? vel[0] : 0.0, vel ? vel[1] : 0.0, vel ? vel[2] : 0.0});
    vol.push_back(M_PI / 6.0 * kD * kD * kD);
    m.push_back(2500.0 * vol.back());
  }
  void point(double a, double b, double c) {
    px.insert(px.end(), {a, b, c});
    pv.insert(pv.end(), {0.0, 0.0, 0.0});
    pm.push_back(1e-3);
  }
  /// Points of spacing s at (a + 1/2) s over the column's cross-section, up to z1.
  void point_lattice(double s, double z1) {
    for (double a = 0.5 * s; a < 0.16; a += s)
      for (double b = 0.5 * s; b < 0.16; b += s)
        for (double c = 0.5 * s; c < z1; c += s) point(a, b, c);
  }
  void lattice(double x1, double y1, double z1, const std::function<bool(double, double, double)> &inside,
               const std::function<double(double)> &vx = nullptr) {
    for (double a = 0.5 * kD; a < x1; a += kD)
      for (double b = 0.5 * kD; b < y1; b += kD)
        for (double c = 0.5 * kD; c < z1; c += kD)
          if (inside(a, b, c)) {
            const double vel[3] = {vx ? vx(c) : 0.0, 0.0, 0.0};
            grain(a, b, c, vel);
          }
  }
};

// x, y periodic over 0.16 m (8 level-set cells); z open over [0, 0.4].
mpm::Decomposition column_box(double zhi = 0.4) {
  const double lo[3] = {0, 0, 0}, hi[3] = {0.16, 0.16, zhi};
  const bool per[3] = {true, true, false};
  return mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
}

mpm::OracleParams params(double depth, double half) {
  mpm::OracleParams p;
  p.h = kH;
  p.refine = 2;
  p.window = kHl;  // one level-set cell: 8 lattice sites
  p.phi_threshold = 0.3;
  p.depth = depth;
  p.half_thickness = half;
  p.shear_persist = 1;  // oracle 2's tests look at what one update flags; AFlagMustPersist... tests more
  return p;
}

// Level-set node k along z sits at (k + 1/2) hl.
double node_z(int k) { return (k + 0.5) * kHl; }

TEST(ZoneOracle, SlabDistanceIsDepthBelowTheNearerFace) {
  // A slab filling z in [0, 0.32): both faces are interfaces (nothing below z = 0 either).
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  const double L = 0.08, delta = 0.02, cap = L + delta + kHl;
  mpm::ZoneOracle oracle(params(L, delta), column_box());
  auto in = e.input();
  oracle.update(in);
  double worst = 0.0;
  int dense = 0;
  for (int k = 0; k < 16; ++k) {
    const double x[3] = {0.05, 0.07, node_z(k)};
    double dist, phi, xi;
    ASSERT_TRUE(oracle.sample(x, dist, phi, xi));
    EXPECT_NEAR(phi, M_PI / 6.0, 1e-12);  // 8 whole lattice sites per level-set cell
    ++dense;
    const double exact = std::min(cap, std::min(node_z(k), 0.32 - node_z(k)));
    worst = std::max(worst, std::abs(dist - exact));
  }
  // The faces are found by linear interpolation of phi across the cell beyond the last dense node:
  // (phi - phi_T)/phi = 0.427 hl past its centre, 0.073 hl short of the true face.
  EXPECT_EQ(dense, 16);
  EXPECT_NEAR(worst, 0.0727 * kHl, 0.002 * kHl);
  const double above[3] = {0.05, 0.05, 0.35};
  double dist = 1, phi = 1, xi = 1;
  ASSERT_TRUE(oracle.sample(above, dist, phi, xi));
  EXPECT_EQ(phi, 0.0);
  EXPECT_EQ(dist, 0.0);
}

TEST(ZoneOracle, BallDistanceWithinOneLevelSetCell) {
  Elements e;
  const double c = 0.2, R = 0.15;
  auto inside = [&](double a, double b, double z) {
    return (a - c) * (a - c) + (b - c) * (b - c) + (z - c) * (z - c) < R * R;
  };
  e.lattice(0.4, 0.4, 0.4, inside);
  const double lo[3] = {0, 0, 0}, hi[3] = {0.4, 0.4, 0.4};
  const bool per[3] = {false, false, false};
  const double L = 0.08, delta = 0.02, cap = L + delta + kHl;
  mpm::ZoneOracle oracle(params(L, delta), mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per));
  auto in = e.input();
  oracle.update(in);
  double worst = 0.0;
  int checked = 0;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 20; ++k) {
        const double x[3] = {node_z(i), node_z(j), node_z(k)};
        const double r = std::sqrt((x[0] - c) * (x[0] - c) + (x[1] - c) * (x[1] - c) + (x[2] - c) * (x[2] - c));
        if (r > R - kHl) continue;  // well inside only: the surface cells are partly filled
        double dist, phi, xi;
        ASSERT_TRUE(oracle.sample(x, dist, phi, xi));
        worst = std::max(worst, std::abs(dist - std::min(cap, R - r)));
        ++checked;
      }
  // The lattice's own staircase and the window put the phi_T crossing within one level-set cell of the
  // sphere (measured 0.31 hl); closest-point propagation adds no error of its own beyond that.
  EXPECT_GT(checked, 1000);  // 4/3 pi (R - hl)^3 / hl^3 = 1150 nodes
  EXPECT_LT(worst, 0.5 * kHl);  // measured 0.31 hl
  std::printf("ball: %d nodes, largest distance error %.3f hl\n", checked, worst / kHl);
}

// Labels of the slab's MPM cells from the thresholds L - delta and L + delta (whole multiples of hl, so
// that no node distance sits on a threshold): node distances are (n + 1/2) hl - 0.073 hl.
TEST(ZoneOracle, SlabLabelsFollowTheThresholds) {
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  const double L = 0.08, delta = 0.02;  // discrete if d <= 3 hl everywhere in the cell, continuum if >= 5 hl
  mpm::ZoneOracle oracle(params(L, delta), column_box());
  auto in = e.input();
  oracle.update(in);
  // MPM cells along z: nodes of cell c at (2c + 1/2) hl and (2c + 3/2) hl; depth below the nearer face.
  // Nearer-face distances (n + 0.427) hl, capped at L + delta + hl = 6 hl: the slab's 8 cells read
  // D (0.4, 1.4), H (2.4, 3.4), H (4.4, 5.4), C, C, H, H, D; the empty cells above are discrete.
  using Z = mpm::Zone;
  const Z expect[10] = {Z::discrete, Z::hybrid, Z::hybrid, Z::continuum, Z::continuum,
                        Z::hybrid,   Z::hybrid, Z::discrete, Z::discrete, Z::discrete};
  for (int c = 0; c < 10; ++c)
    for (int a = 0; a < 4; ++a) {
      const double x[3] = {(a + 0.5) * kH, 0.02, (c + 0.5) * kH};
      EXPECT_EQ(static_cast<int>(label_at(oracle, x)), static_cast<int>(expect[c])) << "cell " << c;
    }
}

// A band 2 delta narrower than the level-set spacing: by distance alone the slab's cell next to a face
// is discrete (nodes 0.43, 1.43 hl <= 1.5 hl) and the one above it continuum (2.43, 3.43 hl >= 2.3 hl),
// grains on continuum with no twins between them. The rim makes the second one hybrid.
TEST(ZoneOracle, DistanceLabelsGetAHybridRimToo) {
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  mpm::ZoneOracle oracle(params(1.9 * kHl, 0.4 * kHl), column_box());
  auto in = e.input();
  oracle.update(in);
  using Z = mpm::Zone;
  const Z expect[8] = {Z::discrete, Z::hybrid, Z::continuum, Z::continuum,
                       Z::continuum, Z::continuum, Z::hybrid, Z::discrete};
  for (int c = 0; c < 8; ++c)
    for (int a = 0; a < 4; ++a) {
      const double x[3] = {(a + 0.5) * kH, 0.02, (c + 0.5) * kH};
      EXPECT_EQ(static_cast<int>(label_at(oracle, x)), static_cast<int>(expect[c])) << "cell " << c;
    }
}

// At the default depth every face of a slab keeps a cell wholly inside the material that is discrete,
// wherever the face lies against the grid (the old default, L - delta = 0.75 h, left none at some offsets).
TEST(ZoneOracle, DefaultDepthKeepsAWholeDiscreteCellUnderEveryFace) {
  const double delta = 0.25 * kHl;
  const double L = mpm::depth_for_a_discrete_layer(kH, 2, delta);
  EXPECT_DOUBLE_EQ(L, delta + 1.75 * kH);
  for (int k = 0; k < 4; ++k) {
    const double z0 = 0.05 + 0.25 * k * kH, z1 = z0 + 0.2;  // the slab's faces
    Elements e;
    for (double a = 0.5 * kD; a < 0.16; a += kD)
      for (double b = 0.5 * kD; b < 0.16; b += kD)
        for (double c = z0 + 0.5 * kD; c < z1; c += kD) e.grain(a, b, c);
    mpm::ZoneOracle oracle(params(L, delta), column_box());
    auto in = e.input();
    oracle.update(in);
    bool bottom = false, top = false;
    for (int c = 0; c < 10; ++c) {
      const double lo = c * kH, hi = lo + kH, x[3] = {0.02, 0.02, lo + 0.5 * kH};
      if (lo < z0 || hi > z1 || label_at(oracle, x) != mpm::Zone::discrete) continue;
      bottom |= lo - z0 < kH;
      top |= z1 - hi < kH;
    }
    EXPECT_TRUE(bottom && top) << "faces at " << z0 << " and " << z1;
  }
}

TEST(ZoneOracle, NoCellGoesStraightBetweenDiscreteAndContinuum) {
  const double L = 0.08, delta = 0.02;
  mpm::ZoneOracle oracle(params(L, delta), column_box());
  Elements thick, thin;
  thick.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  thin.lattice(0.16, 0.16, 0.16, [](double, double, double) { return true; });
  const double core[3] = {0.02, 0.02, 4.5 * kH};  // continuum in the thick slab, above the thin one
  const double mid[3] = {0.02, 0.02, 3.5 * kH};   // continuum in the thick slab, discrete in the thin one
  auto in_thick = thick.input(), in_thin = thin.input();
  oracle.update(in_thick);
  ASSERT_EQ(label_at(oracle, mid), mpm::Zone::continuum);
  ASSERT_EQ(label_at(oracle, core), mpm::Zone::continuum);
  oracle.update(in_thin);
  EXPECT_EQ(label_at(oracle, mid), mpm::Zone::hybrid);   // would be discrete: one period as hybrid first
  EXPECT_EQ(label_at(oracle, core), mpm::Zone::hybrid);  // emptied: hybrid first as well
  oracle.update(in_thin);
  EXPECT_EQ(label_at(oracle, mid), mpm::Zone::discrete);
  oracle.update(in_thick);
  EXPECT_EQ(label_at(oracle, mid), mpm::Zone::hybrid);  // and back: discrete -> hybrid -> continuum
  oracle.update(in_thick);
  EXPECT_EQ(label_at(oracle, mid), mpm::Zone::continuum);
}

// A restart file carries the labels: an oracle that restores them applies the same hysteresis as the
// one that computed them, and one that starts without them does not.
TEST(ZoneOracle, RestoredLabelsCarryTheHysteresis) {
  const double L = 0.08, delta = 0.02;
  Elements thick, thin;
  thick.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  thin.lattice(0.16, 0.16, 0.16, [](double, double, double) { return true; });
  const double mid[3] = {0.02, 0.02, 3.5 * kH};  // continuum in the thick slab, discrete in the thin one
  auto in_thick = thick.input(), in_thin = thin.input();
  mpm::ZoneOracle before(params(L, delta), column_box());
  before.update(in_thick);
  ASSERT_EQ(label_at(before, mid), mpm::Zone::continuum);
  const auto saved = before.owned_labels();
  EXPECT_EQ(static_cast<long>(saved.size()), before.owned_counts()[0] + before.owned_counts()[1] + before.owned_counts()[2]);

  mpm::ZoneOracle restored(params(L, delta), column_box()), fresh(params(L, delta), column_box());
  restored.restore_labels(saved);
  EXPECT_EQ(label_at(restored, mid), mpm::Zone::continuum);
  EXPECT_EQ(restored.owned_counts(), before.owned_counts());
  restored.update(in_thin);
  fresh.update(in_thin);
  EXPECT_EQ(label_at(restored, mid), mpm::Zone::hybrid);  // as `before` would: one period as hybrid
  EXPECT_EQ(label_at(fresh, mid), mpm::Zone::discrete);   // no history, no hysteresis
}

TEST(ZoneOracle, MaterialPointsAreDense) {
  // A slab of points under a layer of grains: the points' region counts as dense whatever their mass,
  // so the depth is measured from the grains' top only.
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double z) { return z > 0.24; });
  e.point_lattice(0.01, 0.24);
  mpm::ZoneOracle oracle(params(0.08, 0.02), column_box());
  auto in = e.input();
  oracle.update(in);
  const double x[3] = {0.05, 0.05, node_z(6)};  // 0.13 m below the top, 0.13 m above the floor
  double dist, phi, xi;
  ASSERT_TRUE(oracle.sample(x, dist, phi, xi));
  EXPECT_EQ(phi, 1.0);
  EXPECT_NEAR(dist, 0.08 + 0.02 + kHl, 1e-12);  // beyond the cap: no interface within L + delta
  EXPECT_EQ(label_at(oracle, x), mpm::Zone::continuum);

  // Points 0.035 m apart (1.75 level-set cells, under one grid cell) still fill the slab without holes.
  Elements sparse;
  sparse.lattice(0.16, 0.16, 0.32, [](double, double, double z) { return z > 0.24; });
  sparse.point_lattice(0.035, 0.24);
  mpm::ZoneOracle sparse_oracle(params(0.08, 0.02), column_box());
  auto in_sparse = sparse.input();
  sparse_oracle.update(in_sparse);
  int holes = 0;
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 12; ++k) {
      const double y[3] = {(i + 0.5) * kHl, 0.05, node_z(k)};
      ASSERT_TRUE(sparse_oracle.sample(y, dist, phi, xi));
      holes += phi < 1.0;
    }
  EXPECT_EQ(holes, 0);
}

TEST(ZoneOracle, WallsCountAsInterfacesWhenGiven) {
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  mpm::ZoneOracle oracle(params(0.08, 0.02), column_box());
  auto in = e.input();
  const double core[3] = {0.02, 0.02, 4.5 * kH};
  oracle.update(in);
  EXPECT_EQ(label_at(oracle, core), mpm::Zone::continuum);
  // a wall at x = 0 (periodic images aside): the core cell next to it is within L - delta of it
  mpm::OracleParams p = params(0.08, 0.02);
  p.walls_discrete = true;
  mpm::ZoneOracle with_wall(p, column_box());
  with_wall.update(in, [](const double *x) { return x[0]; });
  with_wall.update(in, [](const double *x) { return x[0]; });
  EXPECT_EQ(label_at(with_wall, core), mpm::Zone::discrete);
}

// Oracle 2: v_x = U tanh((z - z0)/b) localizes shear in a band of a few b around z0. The normalized
// Laplacian flags it; a uniform simple shear (gdot constant) flags nothing.
// A floor under the slab at z = 0 (walls continuum): no interface there, so the depth counts from the top
// only; the deepest cells touch the floor and are continuum.
TEST(ZoneOracle, WallsAreNotAFreeSurface) {
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  mpm::ZoneOracle oracle(params(0.08, 0.02), column_box());
  auto in = e.input();
  auto floor = [](const double *x) { return x[2]; };
  oracle.update(in, floor);
  const double bottom[3] = {0.05, 0.05, node_z(0)}, deep[3] = {0.05, 0.05, node_z(10)};
  double dist, phi, xi;
  ASSERT_TRUE(oracle.sample(bottom, dist, phi, xi));
  EXPECT_NEAR(dist, 0.08 + 0.02 + kHl, 1e-12);  // capped: the top is 0.31 m away
  ASSERT_TRUE(oracle.sample(deep, dist, phi, xi));
  EXPECT_NEAR(dist, 0.32 - node_z(10) - 0.0727 * kHl, 0.002 * kHl);
  EXPECT_EQ(label_at(oracle, bottom), mpm::Zone::continuum);
  // the same slab without the floor: discrete at the bottom
  mpm::ZoneOracle open(params(0.08, 0.02), column_box());
  open.update(in);
  EXPECT_EQ(label_at(open, bottom), mpm::Zone::discrete);
}

TEST(ZoneOracle, ShearBandIsFlaggedAndUniformShearIsNot) {
  const double z0 = 0.16, b = 4 * kD, U = 0.5;
  auto band = [&](double z) { return U * std::tanh((z - z0) / b); };
  auto uniform = [&](double z) { return 2.0 * (z - z0); };
  auto run = [&](const std::function<double(double)> &vx, double threshold) {
    Elements e;
    e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; }, vx);
    mpm::OracleParams p = params(0.04, 0.01);  // shallow: the interior is continuum without oracle 2
    p.shear_threshold = threshold;
    p.grain_length = kD;
    p.rate_floor = 0.1;
    auto oracle = std::make_unique<mpm::ZoneOracle>(p, column_box());
    auto in = e.input();
    oracle->update(in);
    return oracle;
  };
  // xi measured at the band's centre and a few b away, to state the threshold against
  auto probe = run(band, 0.0);
  auto xi_at = [&](mpm::ZoneOracle &o, double z) {
    const double x[3] = {0.05, 0.05, z};
    double dist, phi, xi;
    EXPECT_TRUE(o.sample(x, dist, phi, xi));
    return xi;
  };
  ASSERT_EQ(xi_at(*probe, z0), 0.0);  // oracle 2 off: nothing computed
  auto flagged = run(band, 0.05);
  const double centre = std::max(xi_at(*flagged, z0 - 0.5 * kHl), xi_at(*flagged, z0 + 0.5 * kHl));
  const double far = std::max(xi_at(*flagged, z0 - 3.5 * kHl), xi_at(*flagged, z0 + 3.5 * kHl));
  std::printf("band: xi %.3f at the centre, %.4f at 3.5 hl = 1.75 b; mean rate %.3f 1/s\n", centre, far,
              flagged->mean_rate());
  // Continuous values: <gdot> = U/H = 1.56 1/s, gdot_band = U/2b = 6.25 1/s, so xi ~ 2 (ell/b)^2 x 4 = 0.5
  // at the centre; 1.75 b out, gdot = 1.4 1/s and xi ~ 4 (ell/b)^2 x 0.9 = 0.22 (the tail starts);
  // at 3.5 b, 0.004. The grid (hl = b/2) lowers the peaks; 0.05 sits between band and far field.
  EXPECT_NEAR(flagged->mean_rate(), U / 0.32, 0.2 * U / 0.32);
  EXPECT_GT(centre, 0.2);
  const double tail = std::max(xi_at(*flagged, z0 - 7.5 * kHl), xi_at(*flagged, z0 + 6.5 * kHl));
  EXPECT_LT(tail, 0.02);
  std::printf("band: xi %.4f at 3.5 b\n", tail);
  const double in_band[3] = {0.05, 0.05, z0 - 0.5 * kH};
  EXPECT_EQ(label_at(*flagged, in_band), mpm::Zone::discrete);
  EXPECT_EQ(label_at(*probe, in_band), mpm::Zone::continuum);
  EXPECT_LT(far, centre);
  // the count of cells oracle 2 changed (f_ID[32]): every discrete cell beyond the distance's own
  EXPECT_EQ(probe->owned_shear_promoted(), 0);
  EXPECT_GT(flagged->owned_shear_promoted(), 0);
  EXPECT_EQ(flagged->owned_shear_promoted(), flagged->owned_counts()[0] - probe->owned_counts()[0]);

  auto plain = run(uniform, 0.05);
  double worst = 0.0;
  for (int k = 1; k < 15; ++k) worst = std::max(worst, xi_at(*plain, node_z(k)));
  EXPECT_LT(worst, 1e-9);  // linear velocity: central and one-sided differences are exact
  EXPECT_EQ(label_at(*plain, in_band), mpm::Zone::continuum);
  EXPECT_EQ(plain->owned_shear_promoted(), 0);
}

// A band flagged inside a thick continuum: its discrete cells get a hybrid rim (the distance's labels are
// graded, oracle 2's would not be), so that grains and continuum meet through coupled twins, never
// directly. The rim counts as changed by oracle 2 (f_ID[32]).
TEST(ZoneOracle, OracleTwoGivesItsDiscreteCellsAHybridRim) {
  const double z0 = 0.24, b = 4 * kD, U = 0.5, top = 0.48;
  Elements e;
  e.lattice(0.16, 0.16, top, [](double, double, double) { return true; },
            [&](double z) { return U * std::tanh((z - z0) / b); });
  auto in = e.input();
  auto oracle = [&](double threshold) {
    mpm::OracleParams p = params(0.04, 0.01);
    p.shear_threshold = threshold;
    p.grain_length = kD;
    p.rate_floor = 0.1;
    auto o = std::make_unique<mpm::ZoneOracle>(p, column_box(0.56));
    o->update(in);
    return o;
  };
  auto layer = [](const mpm::ZoneOracle &o, int k) {
    const double x[3] = {0.05, 0.09, (k + 0.5) * kH};
    return label_at(o, x);
  };
  auto probe = oracle(1e9);   // xi computed, nothing flagged
  auto flagged = oracle(0.22);  // the two layers at the band's centre (xi 0.27 there, below 0.22 a layer out)
  for (int k = 3; k <= 8; ++k) ASSERT_EQ(layer(*probe, k), mpm::Zone::continuum) << "layer " << k;
  EXPECT_EQ(layer(*flagged, 5), mpm::Zone::discrete);
  EXPECT_EQ(layer(*flagged, 6), mpm::Zone::discrete);
  EXPECT_EQ(layer(*flagged, 4), mpm::Zone::hybrid);  // the rim
  EXPECT_EQ(layer(*flagged, 7), mpm::Zone::hybrid);
  EXPECT_EQ(layer(*flagged, 3), mpm::Zone::continuum);  // one cell only
  EXPECT_EQ(layer(*flagged, 8), mpm::Zone::continuum);
  int touching = 0;
  for (const auto &kv : flagged->labels()) {
    if (kv.second != mpm::Zone::continuum) continue;
    for (long a = -1; a <= 1; ++a)
      for (long bb = -1; bb <= 1; ++bb)
        for (long c = -1; c <= 1; ++c) {
          auto nb = flagged->labels().find(mpm::CellIndex{kv.first.i + a, kv.first.j + bb, kv.first.k + c});
          touching += nb != flagged->labels().end() && nb->second == mpm::Zone::discrete;
        }
  }
  EXPECT_EQ(touching, 0);
  // 16 cells a layer: two layers made discrete and two made hybrid
  EXPECT_EQ(flagged->owned_shear_promoted(), 64);
  EXPECT_EQ(flagged->owned_counts()[0] - probe->owned_counts()[0], 32);
  EXPECT_EQ(flagged->owned_counts()[1] - probe->owned_counts()[1], 32);
}

// shear_persist N: a cell goes discrete only after N updates in a row with xi above the threshold (a band
// persists, a slip does not); one update without a flag starts the count again. The count is in a
// restart file: an oracle that restores it goes on counting, one that does not starts from zero.
TEST(ZoneOracle, AFlagMustPersistBeforeACellGoesDiscrete) {
  const double z0 = 0.24, b = 4 * kD, U = 0.5, top = 0.48;
  Elements band, still;
  band.lattice(0.16, 0.16, top, [](double, double, double) { return true; },
               [&](double z) { return U * std::tanh((z - z0) / b); });
  still.lattice(0.16, 0.16, top, [](double, double, double) { return true; });
  auto in_band = band.input(), in_still = still.input();
  mpm::OracleParams p = params(0.04, 0.01);
  p.shear_threshold = 0.22;  // the two layers at the band's centre (as in the rim test)
  p.grain_length = kD;
  p.rate_floor = 0.1;
  p.shear_persist = 3;
  const double centre[3] = {0.05, 0.09, 5.5 * kH};
  using Z = mpm::Zone;
  auto labels_over = [&](mpm::ZoneOracle &o, const std::vector<const mpm::OracleInput *> &updates) {
    std::vector<Z> out;
    for (const mpm::OracleInput *in : updates) {
      o.update(*in);
      out.push_back(label_at(o, centre));
    }
    return out;
  };
  mpm::ZoneOracle steady(p, column_box(0.56));
  // flags 1 and 2: still continuum; the third sends it discrete, through hybrid
  EXPECT_EQ(labels_over(steady, {&in_band, &in_band, &in_band, &in_band}),
            (std::vector<Z>{Z::continuum, Z::continuum, Z::hybrid, Z::discrete}));
  mpm::ZoneOracle slips(p, column_box(0.56));
  EXPECT_EQ(labels_over(slips, {&in_band, &in_band, &in_still, &in_band, &in_band}),
            (std::vector<Z>{Z::continuum, Z::continuum, Z::continuum, Z::continuum, Z::continuum}));
  EXPECT_EQ(slips.owned_shear_promoted(), 0);
  mpm::OracleParams once = p;
  once.shear_persist = 1;
  mpm::ZoneOracle at_once(once, column_box(0.56));
  at_once.update(in_band);
  EXPECT_EQ(label_at(at_once, centre), Z::discrete);  // no earlier label: straight to discrete

  mpm::ZoneOracle writer(p, column_box(0.56));
  labels_over(writer, {&in_band, &in_band});
  const auto labels = writer.owned_labels();
  const auto runs = writer.owned_flag_runs();
  EXPECT_EQ(runs.size(), 32u);  // two layers of 16 cells, flagged twice
  for (const auto &kv : runs) EXPECT_EQ(kv.second, 2);
  mpm::ZoneOracle reader(p, column_box(0.56)), forgetful(p, column_box(0.56));
  reader.restore_labels(labels);
  reader.restore_flag_runs(runs);
  forgetful.restore_labels(labels);
  reader.update(in_band);
  forgetful.update(in_band);
  writer.update(in_band);
  EXPECT_EQ(label_at(reader, centre), Z::hybrid);
  EXPECT_EQ(label_at(writer, centre), Z::hybrid);
  EXPECT_EQ(label_at(forgetful, centre), Z::continuum);
  mpm::OracleParams bad = p;
  bad.shear_persist = 0;
  EXPECT_THROW(bad.validate(), mpm::ParameterError);
}

// The grains' velocity noise must not read as localization on a fine grid: oracle 2 differences over a
// fixed length (shear_reach, by default 2 ell), whatever the level-set spacing. Uniform shear with a
// random velocity per grain, on cells of 4 d (hl = 2 d, reach one node) and of 2 d (hl = d, reach two),
// and the same window (rounded to 3 and 7 level-set cells: 0.06 and 0.07 m).
TEST(ZoneOracle, LocalizationSpansAFixedLengthOnAnyGrid) {
  const double z0 = 0.16, A = 0.05;
  std::uint32_t state = 2463534242u;  // xorshift32: the same noise on every platform
  auto noise = [&]() {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return A * (2.0 * (state / 4294967296.0) - 1.0);
  };
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; });
  for (std::size_t g = 0; g < e.m.size(); ++g) {
    e.v[3 * g] = 0.5 * (e.x[3 * g + 2] - z0) + noise();  // gdot 0.25 1/s; noise up to 0.05 m/s per grain
    e.v[3 * g + 1] = noise();
    e.v[3 * g + 2] = noise();
  }
  auto in = e.input();
  auto updated = [&](double h, double reach, const mpm::OracleInput &elements) {
    mpm::OracleParams p = params(0.04, 0.01);
    p.h = h;
    p.window = 0.06;
    p.shear_threshold = 1.0;
    p.grain_length = kD;
    p.rate_floor = 0.1;
    p.shear_reach = reach;
    auto o = std::make_unique<mpm::ZoneOracle>(p, column_box());
    o->update(elements);
    return o;
  };
  auto mean_xi = [&](double h, double reach) {
    auto o = updated(h, reach, in);
    double sum = 0.0;
    int n = 0;
    for (double z = 0.065; z < 0.26; z += 0.01)  // the interior, clear of the bottom and the surface
      for (double x = 0.005; x < 0.16; x += 0.01)
        for (double y = 0.005; y < 0.16; y += 0.01) {
          const double at[3] = {x, y, z};
          double dist, phi, xi;
          EXPECT_TRUE(o->sample(at, dist, phi, xi));
          sum += xi;
          ++n;
        }
    return sum / n;
  };
  const double coarse = mean_xi(kH, 0.0), fine = mean_xi(0.5 * kH, 0.0), fine_one_cell = mean_xi(0.5 * kH, 0.01);
  std::printf("noise xi: %.4f on cells of 4 d, %.4f on 2 d (reach 2 d), %.4f on 2 d (reach d)\n", coarse, fine,
              fine_one_cell);
  // At a fixed reach the finer grid reads no more noise: its window holds 343 grains against 216 (x 0.79
  // in the velocity's noise). Over one cell (half the length) the second difference reads several times more.
  EXPECT_GT(coarse, 0.0);
  EXPECT_LT(fine, coarse);
  EXPECT_GT(fine_one_cell, 2.0 * coarse);

  // A band (half width 4 d) reads about the same on both grids at the fixed reach.
  Elements band;
  band.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; },
               [&](double z) { return 0.5 * std::tanh((z - z0) / (4 * kD)); });
  auto band_in = band.input();
  auto peak_xi = [&](double h) {
    auto o = updated(h, 0.0, band_in);
    double peak = 0.0;
    for (double z = z0 - 0.03; z < z0 + 0.03; z += 0.005) {
      const double at[3] = {0.05, 0.05, z};
      double dist, phi, xi;
      EXPECT_TRUE(o->sample(at, dist, phi, xi));
      peak = std::max(peak, xi);
    }
    return peak;
  };
  const double band_coarse = peak_xi(kH), band_fine = peak_xi(0.5 * kH);
  std::printf("band xi peak: %.4f on cells of 4 d, %.4f on 2 d\n", band_coarse, band_fine);
  EXPECT_NEAR(band_fine, band_coarse, 0.2 * band_coarse);  // the fine window is 17 % wider: a flatter peak
  mpm::OracleParams bad = params(0.04, 0.01);
  bad.shear_reach = -0.01;
  EXPECT_THROW(bad.validate(), mpm::ParameterError);
}

// A flagged band that widens (b -> 1.4 b) lowers xi below the threshold but above shear_release x it:
// with the release threshold its cells stay discrete; without (release 1) they leave, through hybrid.
TEST(ZoneOracle, FlaggedCellsStayDiscreteAboveTheReleaseThreshold) {
  const double z0 = 0.16, U = 0.5;
  auto elements = [&](double b) {
    auto e = std::make_unique<Elements>();
    e->lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; },
               [=](double z) { return U * std::tanh((z - z0) / b); });
    return e;
  };
  auto narrow = elements(4 * kD), wide = elements(5.6 * kD);
  auto in_narrow = narrow->input(), in_wide = wide->input();
  auto oracle = [&](double threshold, double release) {
    mpm::OracleParams p = params(0.04, 0.01);  // shallow: the interior is continuum without oracle 2
    p.shear_threshold = threshold;
    p.shear_release = release;
    p.grain_length = kD;
    p.rate_floor = 0.1;
    return std::make_unique<mpm::ZoneOracle>(p, column_box());
  };
  const double in_band[3] = {0.05, 0.05, z0 - 0.5 * kH};
  auto peak = [&](mpm::ZoneOracle &o) {
    double worst = 0.0, dist, phi, xi;
    for (double dz : {-1.5, -0.5, 0.5, 1.5}) {
      const double x[3] = {in_band[0], in_band[1], z0 + dz * kHl};
      EXPECT_TRUE(o.sample(x, dist, phi, xi));
      worst = std::max(worst, xi);
    }
    return worst;
  };
  auto probe = oracle(1e9, 1.0);  // xi computed, nothing flagged
  probe->update(in_narrow);
  const double xi_narrow = peak(*probe);
  probe->update(in_wide);
  const double xi_wide = peak(*probe);
  const double threshold = 0.5 * (xi_narrow + xi_wide);
  std::printf("release: peak xi %.3f (band b), %.3f (1.4 b); threshold %.3f\n", xi_narrow, xi_wide, threshold);
  ASSERT_LT(xi_wide, threshold);
  ASSERT_GT(xi_wide, 0.5 * threshold);  // between the release (0.5) and the flag threshold

  auto held = oracle(threshold, 0.5), plain = oracle(threshold, 1.0), fresh = oracle(threshold, 0.5);
  held->update(in_narrow);
  plain->update(in_narrow);
  ASSERT_EQ(label_at(*held, in_band), mpm::Zone::discrete);
  ASSERT_EQ(label_at(*plain, in_band), mpm::Zone::discrete);
  held->update(in_wide);
  plain->update(in_wide);
  fresh->update(in_wide);
  EXPECT_EQ(label_at(*held, in_band), mpm::Zone::discrete);
  EXPECT_EQ(label_at(*plain, in_band), mpm::Zone::hybrid);  // on its way to continuum
  EXPECT_EQ(label_at(*fresh, in_band), mpm::Zone::continuum);
  // what oracle 2 changed: the held cells (the distance alone would take them hybrid), nothing in the others
  EXPECT_GT(held->owned_shear_promoted(), 0);
  EXPECT_EQ(plain->owned_shear_promoted(), 0);
  EXPECT_EQ(fresh->owned_shear_promoted(), 0);
  held->update(in_wide);
  EXPECT_EQ(label_at(*held, in_band), mpm::Zone::discrete);  // still above the release threshold
}

// fix_modify ID shear T: the threshold changes from the next update on; 0 switches oracle 2 off.
TEST(ZoneOracle, ShearThresholdCanBeChangedBetweenUpdates) {
  const double z0 = 0.16, U = 0.5;
  Elements e;
  e.lattice(0.16, 0.16, 0.32, [](double, double, double) { return true; },
            [=](double z) { return U * std::tanh((z - z0) / (4 * kD)); });
  auto in = e.input();
  const double in_band[3] = {0.05, 0.05, z0 - 0.5 * kH};
  mpm::OracleParams p = params(0.04, 0.01);
  p.grain_length = kD;
  p.rate_floor = 0.1;  // oracle 2 set up, threshold 0: off
  mpm::ZoneOracle oracle(p, column_box());
  oracle.update(in);
  EXPECT_EQ(label_at(oracle, in_band), mpm::Zone::continuum);
  EXPECT_EQ(oracle.mean_rate(), 0.0);
  oracle.set_shear_threshold(0.05);
  oracle.update(in);
  EXPECT_EQ(label_at(oracle, in_band), mpm::Zone::hybrid);  // on its way from continuum
  oracle.update(in);
  EXPECT_EQ(label_at(oracle, in_band), mpm::Zone::discrete);
  EXPECT_GT(oracle.mean_rate(), 0.0);
  oracle.set_shear_threshold(0.0);
  oracle.update(in);
  EXPECT_EQ(label_at(oracle, in_band), mpm::Zone::hybrid);  // on its way back
  EXPECT_EQ(oracle.owned_shear_promoted(), 0);
  EXPECT_EQ(oracle.mean_rate(), 0.0);
  EXPECT_THROW(oracle.set_shear_threshold(-1.0), mpm::ParameterError);
  mpm::OracleParams bare = params(0.04, 0.01);  // no rate floor or length
  mpm::ZoneOracle without(bare, column_box());
  EXPECT_THROW(without.set_shear_threshold(0.05), mpm::ParameterError);
  EXPECT_EQ(without.params().shear_threshold, 0.0);  // a refused change leaves the oracle as it was
}

TEST(ZoneOracle, ParametersAreValidated) {
  mpm::OracleParams p = params(0.08, 0.02);
  p.half_thickness = 0.08;
  EXPECT_THROW(p.validate(), mpm::ParameterError);
  p = params(0.08, 0.02);
  p.phi_threshold = 1.0;
  EXPECT_THROW(p.validate(), mpm::ParameterError);
  p = params(0.08, 0.02);
  p.shear_threshold = 0.1;  // without grain_length and rate_floor
  EXPECT_THROW(p.validate(), mpm::ParameterError);
  p.grain_length = 0.003;
  p.rate_floor = 1.0;
  EXPECT_NO_THROW(p.validate());
  for (double release : {0.0, 1.5}) {
    p.shear_release = release;
    EXPECT_THROW(p.validate(), mpm::ParameterError);
  }
}

}  // namespace
