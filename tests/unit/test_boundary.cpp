// Walls: contact laws, moving walls, triangle-soup signed distance; grid memory follows the material.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mpm/boundary.h"
#include "mpm/errors.h"
#include "mpm/seeding.h"
#include "mpm/solver.h"
#include "unit_fixtures.h"

namespace {

using Eigen::Vector3d;

mpm::Wall wall_of(mpm::WallContact c, double mu, const Vector3d &velocity = Vector3d::Zero()) {
  mpm::Wall w;
  w.geometry = std::make_shared<mpm::HalfSpace>(Vector3d(0, 0, 0), Vector3d(0, 0, 2));  // normal normalised
  w.contact = c;
  w.friction = mu;
  w.velocity = velocity;
  return w;
}

TEST(Wall, ContactLaws) {
  const Vector3d n(0, 0, 1), v(3.0, 0.0, -1.0);  // approaching the wall, sliding along x
  EXPECT_TRUE(wall_of(mpm::WallContact::Sticky, 0).constrain(v, n).isApprox(Vector3d::Zero()));
  EXPECT_TRUE(wall_of(mpm::WallContact::Slip, 0).constrain(v, n).isApprox(Vector3d(3, 0, 0)));
  // Coulomb: friction removes mu |v_n| = 0.5 of the 3 m/s tangential speed.
  EXPECT_TRUE(wall_of(mpm::WallContact::Coulomb, 0.5).constrain(v, n).isApprox(Vector3d(2.5, 0, 0)));
  // Friction larger than tangential speed / |v_n|: stuck.
  EXPECT_TRUE(wall_of(mpm::WallContact::Coulomb, 4.0).constrain(v, n).isApprox(Vector3d::Zero()));
  // Separating nodes are free.
  const Vector3d away(3.0, 0.0, 1.0);
  EXPECT_TRUE(wall_of(mpm::WallContact::Coulomb, 0.5).constrain(away, n).isApprox(away));
}

TEST(Wall, MovingWallActsInItsOwnFrame) {
  const Vector3d vw(1.0, 0.0, 0.5);
  const auto w = wall_of(mpm::WallContact::Slip, 0.0, vw);
  Vector3d n;
  // The plane z = 0 moving at 0.5 m/s upwards is at z = 1 after 2 s.
  EXPECT_NEAR(w.distance(Vector3d(0, 0, 1.25), 2.0, n), 0.25, 1e-15);
  // A node at rest inside it is pushed out with the wall's normal speed; tangential speed kept.
  EXPECT_TRUE(w.constrain(Vector3d(0, 0, 0), n).isApprox(Vector3d(0, 0, 0.5)));
  EXPECT_TRUE(wall_of(mpm::WallContact::Sticky, 0, vw).constrain(Vector3d(5, 5, 5), n).isApprox(vw));
}

// Unit cube [0,1]^3, outward-facing winding (material outside), as 12 triangles.
std::vector<double> cube_soup() {
  const double v[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<double> t;
  for (const auto &tri : f)
    for (int k = 0; k < 3; ++k) t.insert(t.end(), v[tri[k]], v[tri[k]] + 3);
  return t;
}

// A silo-like cylinder (material inside) and an obstacle (material outside): distances and normals
// into the material, along z and along y (whose centre is given as (x, z)), to round-off.
TEST(AxisCylinder, SignedDistanceAndNormalPointIntoTheMaterial) {
  const double cz[2] = {0.1, -0.2};  // (x, y) of a z-axis cylinder
  const mpm::AxisCylinder silo(2, cz, 0.5, true);
  Eigen::Vector3d n;
  EXPECT_NEAR(silo.distance(Eigen::Vector3d(0.1 + 0.3, -0.2, 7.0), n), 0.2, 1e-15);
  EXPECT_LT((n - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(silo.distance(Eigen::Vector3d(0.1, -0.2 - 0.6, 0.0), n), -0.1, 1e-15);
  EXPECT_LT((n - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  const double cy[2] = {1.0, 2.0};  // (x, z) of a y-axis cylinder
  const mpm::AxisCylinder post(1, cy, 0.25, false);
  EXPECT_NEAR(post.distance(Eigen::Vector3d(1.0, 5.0, 2.0 + 0.75), n), 0.5, 1e-15);
  EXPECT_LT((n - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_NEAR(post.distance(Eigen::Vector3d(1.1, -3.0, 2.0), n), -0.15, 1e-15);
  EXPECT_LT((n - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_THROW(mpm::AxisCylinder(3, cy, 1.0, true), mpm::ParameterError);
  EXPECT_THROW(mpm::AxisCylinder(0, cy, 0.0, true), mpm::ParameterError);
}

TEST(TriangleSoupDistance, MatchesTheCubesSignedDistanceInTheBand) {
  const double spacing = 0.02, band = 0.1;
  mpm::TriangleSoupDistance sdf(cube_soup(), spacing, band);
  Vector3d n;
  // Outside, facing the +x face: distance 0.05, normal +x.
  EXPECT_NEAR(sdf.distance(Vector3d(1.05, 0.5, 0.5), n), 0.05, 1e-6);
  EXPECT_GT(n.x(), 0.99);
  // Inside (wall side): negative.
  EXPECT_NEAR(sdf.distance(Vector3d(0.5, 0.5, 0.97), n), -0.03, 1e-6);
  EXPECT_GT(n.z(), 0.99);
  // Outside the band: +band, no constraint.
  EXPECT_NEAR(sdf.distance(Vector3d(2.0, 0.5, 0.5), n), band, 1e-12);
  // Near an edge, outside: Euclidean distance to the edge, up to trilinear interpolation error.
  EXPECT_NEAR(sdf.distance(Vector3d(1.03, 0.5, 1.04), n), std::hypot(0.03, 0.04), 0.01);
}

// A block of material points (ppc 2) falls under gravity onto a slip wall for `seconds` or `max_steps`
// steps of half the stable time step, whichever ends first; returns the lowest point's height.
double lowest_point_after_falling(std::shared_ptr<const mpm::WallGeometry> geom, double h, const double lo[3],
                                  const double hi[3], const double blo[3], const double bhi[3], double seconds,
                                  int max_steps) {
  const bool per[3] = {false, false, false};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
  const mpm::DruckerPragerParams mat = test_fixtures::granular(1e5, 1000);
  mpm::SolverParams sp;
  sp.h = h;
  sp.gravity[2] = -9.81;
  mpm::Solver solver(sp, mat, dec);
  mpm::Wall w;
  w.geometry = std::move(geom);
  w.contact = mpm::WallContact::Slip;
  solver.add_wall(w);
  mpm::ParticleStore store;
  mpm::seed_box(store, dec, sp.origin, sp.h, 2, blo, bhi, mat.density);
  auto p = store.views();
  const double dt = 0.5 * solver.stable_time_step(p);
  double t = 0.0;
  for (int s = 0; s < max_steps && t < seconds; ++s, t += dt) solver.step(p, dt);
  double zmin = 1e30;
  for (std::size_t i = 0; i < p.count; ++i) zmin = std::min(zmin, p.x[i][2]);
  return zmin;
}

TEST(TriangleSoupDistance, FloorFromTrianglesHoldsABlockLikeAHalfSpace) {
  // Two triangles spanning z = 0, winding counter-clockwise seen from above (+z is the material side).
  const std::vector<double> floor = {-1, -1, 0, 2, -1, 0, 2, 2, 0, -1, -1, 0, 2, 2, 0, -1, 2, 0};
  auto run = [&](std::shared_ptr<const mpm::WallGeometry> geom) {
    const double lo[3] = {-0.1, -0.1, -0.1}, hi[3] = {0.5, 0.5, 0.5};
    const double blo[3] = {0.1, 0.1, 0.0}, bhi[3] = {0.2, 0.2, 0.1};
    return lowest_point_after_falling(geom, 0.02, lo, hi, blo, bhi, 1e30, 300);
  };
  const double z_tri = run(std::make_shared<mpm::TriangleSoupDistance>(floor, 0.01, 0.06));
  const double z_half = run(std::make_shared<mpm::HalfSpace>(Vector3d(0, 0, 0), Vector3d(0, 0, 1)));
  EXPECT_GT(z_tri, 0.0);  // did not fall through
  EXPECT_NEAR(z_tri, z_half, 1e-9);
}

// The solver remembers which nodes the walls at rest leave free. A wall added later must still act on
// them, and a wall the host moves (a translating mesh) is evaluated where it is at every step.
TEST(SolverWalls, RememberedFreeNodesDoNotHideANewOrAMovingWall) {
  const double lo[3] = {-0.1, -0.1, -0.2}, hi[3] = {0.5, 0.5, 0.5};
  const double blo[3] = {0.1, 0.1, 0.05}, bhi[3] = {0.2, 0.2, 0.15};
  const bool per[3] = {false, false, false};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
  const mpm::DruckerPragerParams mat = test_fixtures::granular(1e5, 1000);
  mpm::SolverParams sp;
  sp.h = 0.02;
  sp.gravity[2] = -9.81;
  auto floor_at = [](double z) {
    mpm::Wall w;
    w.geometry = std::make_shared<mpm::HalfSpace>(Vector3d(0, 0, z), Vector3d(0, 0, 1));
    w.contact = mpm::WallContact::Slip;
    return w;
  };
  auto lowest = [](const mpm::ParticleViews &p) {
    double zmin = 1e30;
    for (std::size_t i = 0; i < p.count; ++i) zmin = std::min(zmin, p.x[i][2]);
    return zmin;
  };
  {  // a far floor first (every node of the block is remembered free of it), then one under the block
    mpm::Solver solver(sp, mat, dec);
    solver.add_wall(floor_at(-10.0));
    mpm::ParticleStore store;
    mpm::seed_box(store, dec, sp.origin, sp.h, 2, blo, bhi, mat.density);
    auto p = store.views();
    const double dt = 0.5 * solver.stable_time_step(p);
    for (int s = 0; s < 20; ++s) solver.step(p, dt);
    solver.add_wall(floor_at(0.0));
    for (int s = 0; s < 600; ++s) solver.step(p, dt);
    EXPECT_GT(lowest(p), -0.5 * sp.h);  // held by the new floor (free fall: z below -0.1 by now)
  }
  {  // a floor the host lifts at 0.2 m/s, as fix hybrid/coupling moves a translating mesh's wall
    mpm::Solver solver(sp, mat, dec);
    mpm::Wall w = floor_at(0.0);
    w.moved_by_host = true;
    solver.add_wall(w);
    mpm::ParticleStore store;
    const double rest_lo[3] = {blo[0], blo[1], 0.0}, rest_hi[3] = {bhi[0], bhi[1], 0.1};  // on the floor
    mpm::seed_box(store, dec, sp.origin, sp.h, 2, rest_lo, rest_hi, mat.density);
    auto p = store.views();
    const double dt = 0.5 * solver.stable_time_step(p);
    const double z0 = lowest(p);
    const Vector3d up(0, 0, 0.2);
    double lift = 0.0;
    for (int s = 0; s < 1200; ++s) {
      lift += up[2] * dt;
      solver.move_wall(0, up, Vector3d(0, 0, lift) - up * (solver.time() + dt));
      solver.step(p, dt);
    }
    // The block rides on the floor. Nodes are constrained once the floor has passed them, so material
    // sinks into a moving wall by up to one cell (measured 0.57 h at mid-cell); a wall left where it
    // started would leave the block three cells below the floor.
    ASSERT_GT(lift, 2.5 * sp.h);
    EXPECT_GT(lowest(p), lift - sp.h) << "lift " << lift << ", z0 " << z0;
    EXPECT_LT(lowest(p), lift + 0.5 * sp.h) << "lift " << lift << ", z0 " << z0;
  }
}

// A plate z = 0 over [-1, 1]^2 with a square hole [-a, a]^2 (an orifice), material side +z.
std::vector<double> plate_with_hole(double a) {
  const double O[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, I[4][2] = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  std::vector<double> t;
  auto vertex = [&](const double *xy) { t.insert(t.end(), {xy[0], xy[1], 0.0}); };
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) % 4;
    vertex(O[k]); vertex(O[n]); vertex(I[n]);  // counter-clockwise seen from +z
    vertex(O[k]); vertex(I[n]); vertex(I[k]);
  }
  return t;
}

// Below an orifice nothing is behind a face: the distance there is positive (distance to the rim), so
// the continuum can leave through it. Under the plate itself it is negative.
TEST(TriangleSoupDistance, AnOpenSurfaceIsNotSolidPastItsRim) {
  const double band = 0.2;
  mpm::TriangleSoupDistance sdf(plate_with_hole(0.25), 0.01, band);
  Vector3d n;
  EXPECT_NEAR(sdf.distance(Vector3d(0.6, 0.1, 0.05), n), 0.05, 1e-6);   // above the plate
  EXPECT_NEAR(sdf.distance(Vector3d(0.6, 0.1, -0.05), n), -0.05, 1e-6); // under it: behind the face
  EXPECT_GT(sdf.distance(Vector3d(0.0, 0.0, -0.05), n), 0.19);          // under the hole: free (band)
  EXPECT_NEAR(sdf.distance(Vector3d(0.1, 0.0, -0.05), n), std::hypot(0.15, 0.05), 0.01);  // to the rim
}

// A square floor z = 0 over [-1, 1]^2 and the open tube of walls standing on its rim, up to z = 1, as two
// surfaces (a silo's wall and floor are two meshes), material inside.
std::vector<double> square_floor() {
  return {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, -1, 0, 1, 1, 0, -1, 1, 0};  // counter-clockwise seen from +z
}
std::vector<double> square_tube() {
  const double C[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  std::vector<double> t;
  for (int k = 0; k < 4; ++k) {
    const double *a = C[k], *b = C[(k + 1) % 4];  // seen from inside, a -> b runs clockwise
    t.insert(t.end(), {a[0], a[1], 0, a[0], a[1], 1, b[0], b[1], 1});
    t.insert(t.end(), {a[0], a[1], 0, b[0], b[1], 1, b[0], b[1], 0});
  }
  return t;
}

// Outside the corner where the walls stand on the floor, each surface alone is past its own rim (so
// positive: free), and only their union knows the corner is closed. The plugin joins a wall fix's meshes
// at rest into one surface for this.
TEST(TriangleSoupDistance, TwoOpenSurfacesMeetingAtTheirRimsCloseTheCorner) {
  const double sp = 0.02, band = 0.2;
  std::vector<double> both = square_floor();
  const std::vector<double> tube = square_tube();
  both.insert(both.end(), tube.begin(), tube.end());
  const mpm::TriangleSoupDistance floor(square_floor(), sp, band), walls(tube, sp, band), joined(both, sp, band);
  Vector3d n;
  const Vector3d outside_corner(1.05, 0.3, -0.05), inside(0.9, 0.3, 0.05), under_floor(0.5, 0.3, -0.05);
  EXPECT_NEAR(walls.distance(Vector3d(0.9, 0.3, 0.5), n), 0.1, 1e-3);    // the tube's material side is inside
  EXPECT_NEAR(walls.distance(Vector3d(1.05, 0.3, 0.5), n), -0.05, 1e-3);
  EXPECT_GT(floor.distance(outside_corner, n), 0.0);
  EXPECT_GT(walls.distance(outside_corner, n), 0.0);
  EXPECT_LT(joined.distance(outside_corner, n), 0.0);
  EXPECT_NEAR(joined.distance(inside, n), 0.05, 1e-3);
  EXPECT_NEAR(joined.distance(under_floor, n), -0.05, 1e-3);
}

// A block narrower than the hole falls through it; a block over the plate rests on it. The hole is
// four cells wide, as a silo's orifice may be: every node below it is within the wall's band of the rim.
TEST(TriangleSoupDistance, MaterialFallsThroughAnOrificeAndRestsBesideIt) {
  auto lowest_after_fall = [](double x0) {
    const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    const double blo[3] = {x0 - 0.075, -0.075, 0.05}, bhi[3] = {x0 + 0.075, 0.075, 0.25};
    return lowest_point_after_falling(std::make_shared<mpm::TriangleSoupDistance>(plate_with_hole(0.1), 0.025, 0.15),
                                      0.05, lo, hi, blo, bhi, 0.25, 1 << 30);
  };
  // free fall from 0.05 m for 0.25 s would reach 0.05 - 0.31 = -0.26 m
  EXPECT_LT(lowest_after_fall(0.0), -0.15);
  EXPECT_GT(lowest_after_fall(0.6), -0.01);
}

// Memory follows the occupied cells: the same column in a 1 m and a 20 m box allocates the same
// blocks; only the block table (4 bytes per 64 nodes of the box) grows.
TEST(SparseGrid, MemoryFollowsTheMaterialNotTheBox) {
  auto allocated = [](double box) {
    const double lo[3] = {0, 0, 0}, hi[3] = {box, box, box};
    const bool per[3] = {false, false, false};
    const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
    const mpm::DruckerPragerParams mat = test_fixtures::granular(1e5, 1000);
    mpm::SolverParams sp;
    sp.h = 0.02;
    mpm::Solver solver(sp, mat, dec);
    mpm::ParticleStore store;
    const double clo[3] = {0.2, 0.2, 0.2}, chi[3] = {0.4, 0.4, 0.4};
    mpm::seed_box(store, dec, sp.origin, sp.h, 2, clo, chi, mat.density);
    solver.particles_to_grid(store.views());
    return std::make_pair(solver.grid().active_blocks(), solver.grid().allocated_bytes());
  };
  const auto small = allocated(1.0), big = allocated(20.0);
  EXPECT_EQ(small.first, big.first);
  const double table_growth = (20.0 * 20 * 20 - 1.0) / (0.02 * 0.02 * 0.02) / 64 * 4 * 1.2;  // +20 % for ghosts/rounding
  EXPECT_LT(static_cast<double>(big.second - small.second), table_growth);
  // Dense storage of the 20 m box would be 1e9 nodes x 128 bytes; the sparse grid stays below 10 MB + table.
  EXPECT_LT(static_cast<double>(big.second), 10e6 + table_growth);
}

}  // namespace
