// DEM-MPM velocity coupling on one rank: exact momentum conservation, rigid motion, the coverage rule
// and the common velocity of a uniform mixture.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "mpm/coupling.h"
#include "mpm/kernels.h"
#include "mpm/seeding.h"
#include "mpm/solver.h"
#include "unit_fixtures.h"

namespace {

using test_fixtures::soft_material;
mpm::DruckerPragerParams material() { return soft_material(); }
mpm::Decomposition unit_box() { return test_fixtures::unit_cube_one_rank(); }

struct Grains {
  std::vector<double> x, v, m;
  std::vector<unsigned char> candidate, coupled;
  void add(const Eigen::Vector3d &p, const Eigen::Vector3d &u, double mass) {
    for (int d = 0; d < 3; ++d) {
      x.push_back(p[d]);
      v.push_back(u[d]);
    }
    m.push_back(mass);
    candidate.push_back(1);
    coupled.push_back(0);
  }
  mpm::GrainViews views() {
    mpm::GrainViews g;
    g.count = m.size();
    g.x = mpm::Vec3View(x.data());
    g.v = mpm::Vec3View(v.data());
    g.mass = mpm::ScalarView(m.data());
    return g;
  }
  Eigen::Vector3d momentum() const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < m.size(); ++i) p += m[i] * Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    return p;
  }
};

Eigen::Vector3d point_momentum(mpm::ParticleStore &s) {
  mpm::ParticleViews p = s.views();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < p.count; ++i) sum += p.w(i) * *p.mass[i] * mpm::vec3(p.v, i);
  return sum;
}

// One coupled step in the documented stage order.
void coupled_step(mpm::Solver &s, mpm::Coupling &c, mpm::ParticleStore &store, Grains &g, double dt,
                  mpm::CouplingSummary *summary = nullptr) {
  mpm::ParticleViews p = store.views();
  mpm::GrainViews gv = g.views();
  s.particles_to_grid(p);
  s.reverse_exchange();
  s.grid_update(dt);
  s.apply_boundary_conditions();
  s.forward_exchange();
  const mpm::CouplingSummary sum = c.grains_to_grid(s.grid(), gv, g.candidate.data(), g.coupled.data());
  if (summary) *summary = sum;
  c.reverse_exchange();
  c.constrain(s.grid());
  s.apply_boundary_conditions();
  c.adopt_velocity(s.grid());
  s.forward_exchange();
  c.forward_exchange();
  c.grid_to_grains(gv, dt);
  s.grid_to_particles(p, dt);
  s.return_mapping(p);
  s.advect(p, dt);
}

class CouplingTest : public ::testing::TestWithParam<mpm::KernelType> {
 protected:
  mpm::SolverParams params() const {
    mpm::SolverParams sp;
    sp.h = 0.05;
    sp.kernel = GetParam();
    return sp;
  }
  void SetUp() override {
    solver = std::make_unique<mpm::Solver>(params(), material(), unit_box());
    coupling = std::make_unique<mpm::Coupling>(*solver);
    coupling->set_decomposition(unit_box());
  }
  /// Material points (2x2x2 a cell, density 1000) filling the cube [lo, hi]^3.
  void seed_cube(double lo, double hi, const double *velocity = nullptr) {
    const double l[3] = {lo, lo, lo}, u[3] = {hi, hi, hi};
    mpm::seed_box(store, unit_box(), solver->params().origin, solver->params().h, 2, l, u, 1000.0, velocity);
  }
  std::unique_ptr<mpm::Solver> solver;
  std::unique_ptr<mpm::Coupling> coupling;
  mpm::ParticleStore store;
};

// Random velocities, half-weighted points and grains, some grains outside the material: the sum of
// both systems' momenta is unchanged to round-off (tolerance 1e-12 of the momentum scale).
TEST_P(CouplingTest, ConservesTotalMomentum) {
  mpm::Solver &s = *solver;
  mpm::Coupling &c = *coupling;
  seed_cube(0.3, 0.7);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> vel(-1, 1), pos(0.25, 0.75), mass(0.01, 0.03);
  mpm::ParticleViews p = store.views();
  for (std::size_t i = 0; i < p.count; ++i) {
    for (int d = 0; d < 3; ++d) p.v[i][d] = vel(rng);
    *p.weight[i] = 0.5;
  }
  Grains g;
  for (int i = 0; i < 400; ++i)
    g.add(Eigen::Vector3d(pos(rng), pos(rng), pos(rng)), Eigen::Vector3d(vel(rng), vel(rng), vel(rng)), mass(rng));
  const Eigen::Vector3d before = point_momentum(store) + g.momentum();
  mpm::CouplingSummary sum;
  coupled_step(s, c, store, g, 1e-4, &sum);
  const Eigen::Vector3d after = point_momentum(store) + g.momentum();
  EXPECT_GT(sum.coupled_grains, 100u);
  EXPECT_LT(sum.coupled_grains, 400u);  // grains near and beyond the edge are not covered
  const double scale = 0.5 * 1000.0 * 0.064 + 400 * 0.02;
  EXPECT_LT((after - before).norm(), 1e-12 * scale) << (after - before).transpose();
}

// Everything moving at one velocity keeps it: points, coupled and uncoupled grains.
TEST_P(CouplingTest, RigidTranslationStaysRigid) {
  mpm::Solver &s = *solver;
  mpm::Coupling &c = *coupling;
  const Eigen::Vector3d u(0.3, -0.2, 0.1);
  seed_cube(0.3, 0.7, u.data());
  Grains g;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0.3, 0.7);
  for (int i = 0; i < 200; ++i) g.add(Eigen::Vector3d(pos(rng), pos(rng), pos(rng)), u, 0.02);
  const std::vector<double> x0 = g.x;
  const double dt = 1e-3;
  for (int step = 0; step < 10; ++step) coupled_step(s, c, store, g, dt);
  mpm::ParticleViews p = store.views();
  for (std::size_t i = 0; i < p.count; ++i) EXPECT_LT((mpm::vec3(p.v, i) - u).norm(), 1e-12);
  for (std::size_t i = 0; i < g.m.size(); ++i) {
    const Eigen::Vector3d v(g.v[3 * i], g.v[3 * i + 1], g.v[3 * i + 2]);
    EXPECT_LT((v - u).norm(), 1e-12);
    // The host integrator is not run here, so only the coupling's correction moves grains: none.
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(g.x[3 * i + d], x0[3 * i + d], 1e-15);
  }
}

// A grain takes part only when its whole stencil carries MPM mass, and only when it is a candidate.
TEST_P(CouplingTest, CouplesOnlyCoveredCandidates) {
  mpm::Solver &s = *solver;
  mpm::Coupling &c = *coupling;
  seed_cube(0.3, 0.7);
  Grains g;
  g.add(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1, 0, 0), 0.02);    // deep inside
  g.add(Eigen::Vector3d(0.52, 0.5, 0.5), Eigen::Vector3d(1, 0, 0), 0.02);   // inside, not a candidate
  g.add(Eigen::Vector3d(0.9, 0.5, 0.5), Eigen::Vector3d(1, 0, 0), 0.02);    // far outside
  g.add(Eigen::Vector3d(0.7 + s.params().h, 0.5, 0.5), Eigen::Vector3d(1, 0, 0), 0.02);  // stencil leaves
  g.candidate[1] = 0;
  mpm::CouplingSummary sum;
  coupled_step(s, c, store, g, 1e-4, &sum);
  EXPECT_EQ(sum.coupled_grains, 1u);
  EXPECT_EQ(g.coupled[0], 1);
  EXPECT_EQ(g.coupled[1], 0);
  EXPECT_EQ(g.coupled[2], 0);
  EXPECT_EQ(g.coupled[3], 0);
  EXPECT_LT(g.v[0], 1.0);     // the coupled grain was slowed by the material at rest
  EXPECT_EQ(g.v[3], 1.0);     // the others were not touched
  EXPECT_EQ(g.v[6], 1.0);
  EXPECT_EQ(g.v[9], 1.0);
}

// Grains on a lattice inside resting material: every node with DEM mass has the same mass ratio, so an
// interior grain ends with exactly the mixture's mean velocity (1e-12).
TEST_P(CouplingTest, UniformMixtureTakesMeanVelocity) {
  mpm::Solver &s = *solver;
  mpm::Coupling &c = *coupling;
  const double h = s.params().h;
  seed_cube(0.1, 0.9);
  const double point_mass_per_cell = 1000.0 * h * h * h;
  // One grain a cell on a lattice of spacing h: by the partition of unity every node it reaches gets
  // the same DEM mass, a quarter of the MPM node mass, so v = 1 x 1/4 / (1 + 1/4) = 0.2.
  Grains g;
  for (double x = 0.25 + 0.3 * h; x < 0.75; x += h)
    for (double y = 0.25 + 0.3 * h; y < 0.75; y += h)
      for (double z = 0.25 + 0.3 * h; z < 0.75; z += h)
        g.add(Eigen::Vector3d(x, y, z), Eigen::Vector3d(1, 0, 0), 0.25 * point_mass_per_cell);
  coupled_step(s, c, store, g, 1e-5);
  const double expected = 0.25 / 1.25;
  int checked = 0;
  for (std::size_t i = 0; i < g.m.size(); ++i) {
    // Interior: every node of the stencil (1.5 h) only sees grains from a full lattice (another 1.5 h).
    const Eigen::Vector3d x(g.x[3 * i], g.x[3 * i + 1], g.x[3 * i + 2]);
    if ((x.array() > 0.25 + 3.1 * h).all() && (x.array() < 0.75 - 3.1 * h).all()) {
      EXPECT_NEAR(g.v[3 * i], expected, 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

// Grains are scattered and gathered a shared stencil at a time, in an order of their own. Shuffled
// grains, many to a stencil: every node's DEM mass and momentum, and every grain's increment, equal the
// per-grain sums N_ig m_g and sum_i N_ig (v_i - v_old_i) (1e-13 of their scale).
TEST_P(CouplingTest, StencilRunsMatchPerGrainSums) {
  mpm::Solver &s = *solver;
  mpm::Coupling &c = *coupling;
  seed_cube(0.2, 0.8);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> vel(-1, 1), pos(0.2, 0.8), mass(0.01, 0.03);
  mpm::ParticleViews p = store.views();
  for (std::size_t i = 0; i < p.count; ++i)
    for (int d = 0; d < 3; ++d) p.v[i][d] = vel(rng);
  Grains g;
  for (int i = 0; i < 3000; ++i)
    g.add(Eigen::Vector3d(pos(rng), pos(rng), pos(rng)), Eigen::Vector3d(vel(rng), vel(rng), vel(rng)), mass(rng));
  for (int i = 0; i < 3000; i += 7) g.candidate[i] = 0;
  mpm::GrainViews gv = g.views();
  s.particles_to_grid(p);
  s.reverse_exchange();
  s.grid_update(1e-4);
  s.apply_boundary_conditions();
  s.forward_exchange();
  const mpm::CouplingSummary sum = c.grains_to_grid(s.grid(), gv, g.candidate.data(), g.coupled.data());
  ASSERT_GT(sum.coupled_grains, 1000u);
  const double *o = s.params().origin;
  const double h = s.params().h;
  auto for_each_weight = [&](std::size_t i, auto &&f) {
    if (GetParam() == mpm::KernelType::QuadraticBSpline) {
      const mpm::Stencil3<mpm::QuadraticBSpline> st(&g.x[3 * i], o, h);
      for (int n = 0; n < st.size; ++n) f(st.base[0] + n / 9, st.base[1] + n / 3 % 3, st.base[2] + n % 3, st.weight[n]);
    } else {
      const mpm::Stencil3<mpm::LinearHat> st(&g.x[3 * i], o, h);
      for (int n = 0; n < st.size; ++n) f(st.base[0] + n / 4, st.base[1] + n / 2 % 2, st.base[2] + n % 2, st.weight[n]);
    }
  };
  std::map<std::array<int, 3>, std::array<double, 4>> expected;
  std::size_t coupled = 0;
  for (std::size_t i = 0; i < g.m.size(); ++i) {
    if (!g.coupled[i]) continue;
    ++coupled;
    EXPECT_TRUE(g.candidate[i]);
    for_each_weight(i, [&](int a, int b, int k, double w) {
      std::array<double, 4> &e = expected[{a, b, k}];
      e[0] += w * g.m[i];
      for (int d = 0; d < 3; ++d) e[1 + d] += w * g.m[i] * g.v[3 * i + d];
    });
  }
  EXPECT_EQ(coupled, sum.coupled_grains);
  for (const auto &[node, e] : expected) {
    const mpm::GridNode *n = c.grid().find(node[0], node[1], node[2]);
    ASSERT_NE(n, nullptr);
    EXPECT_NEAR(n->mass, e[0], 1e-13 * 0.03 * 3000);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(n->momentum[d], e[1 + d], 1e-13 * 0.03 * 3000);
  }
  c.reverse_exchange();
  c.constrain(s.grid());
  s.apply_boundary_conditions();
  c.adopt_velocity(s.grid());
  c.forward_exchange();
  std::vector<double> dv(3 * g.m.size(), 0.0);
  for (std::size_t i = 0; i < g.m.size(); ++i) {
    if (!g.coupled[i]) continue;
    for_each_weight(i, [&](int a, int b, int k, double w) {
      const mpm::GridNode *n = c.grid().find(a, b, k);
      for (int d = 0; d < 3; ++d) dv[3 * i + d] += w * (n->velocity[d] - n->velocity_old[d]);
    });
  }
  const std::vector<double> v0 = g.v;
  c.grid_to_grains(gv, 1e-4);
  double largest = 0.0;
  for (std::size_t i = 0; i < 3 * g.m.size(); ++i) {
    EXPECT_NEAR(g.v[i] - v0[i], dv[i], 1e-13);
    largest = std::max(largest, std::abs(dv[i]));
  }
  EXPECT_GT(largest, 0.1);  // the increments are not trivially zero
}

// The coupling's ordering: ascending upper words, stable among equal ones, a permutation of its input,
// for keys spanning one, two and three 11-bit digits.
TEST(CouplingOrder, RadixSortIsStableAndComplete) {
  std::mt19937 rng(5);
  for (std::uint64_t range : {std::uint64_t{1}, std::uint64_t{1000}, std::uint64_t{1} << 20, std::uint64_t{1} << 31}) {
    std::uniform_int_distribution<std::uint64_t> key(0, range - 1);
    std::vector<std::uint64_t> keys, scratch;
    for (std::uint64_t i = 0; i < 5000; ++i) keys.push_back(key(rng) << 32 | i);
    std::vector<std::uint64_t> expected = keys;
    std::stable_sort(expected.begin(), expected.end(),
                     [](std::uint64_t a, std::uint64_t b) { return (a >> 32) < (b >> 32); });
    mpm::radix_sort_by_upper_word(keys, scratch);
    EXPECT_EQ(keys, expected) << "key range " << range;
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, CouplingTest,
                         ::testing::Values(mpm::KernelType::QuadraticBSpline, mpm::KernelType::Linear));

}  // namespace
