#include <gtest/gtest.h>

#include <random>

#include "mpm/kernels.h"

namespace {

// Weights are sums of a few products of O(1) numbers: round-off is a few ulp.
constexpr double kRoundOff = 1e-14;

template <class K>
class KernelTest : public ::testing::Test {};
using Kernels = ::testing::Types<mpm::QuadraticBSpline, mpm::LinearHat>;
TYPED_TEST_SUITE(KernelTest, Kernels);

TYPED_TEST(KernelTest, PartitionOfUnityAndZeroGradientSum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 7.0);
  const double origin[3] = {-0.3, 0.1, 2.0};
  const double h = 0.37;
  for (int trial = 0; trial < 1000; ++trial) {
    const double x[3] = {u(rng), u(rng), u(rng)};
    mpm::Stencil3<TypeParam> st(x, origin, h);
    double sum_w = 0.0, sum_g[3] = {0, 0, 0};
    for (int n = 0; n < st.size; ++n) {
      EXPECT_GE(st.weight[n], 0.0);
      sum_w += st.weight[n];
      for (int d = 0; d < 3; ++d) sum_g[d] += st.gradient[n][d];
    }
    EXPECT_NEAR(sum_w, 1.0, kRoundOff);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(sum_g[d], 0.0, kRoundOff / h);
  }
}

// Both kernels reproduce linear fields: sum_i N_i x_i = x and sum_i x_i dN_i/dx = 1.
TYPED_TEST(KernelTest, ReproducesLinearFields) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  const double h = 0.5;
  for (int trial = 0; trial < 1000; ++trial) {
    const double s = u(rng);
    std::array<double, TypeParam::width> w, dw;
    const int base = TypeParam::stencil(s, w, dw);
    double xs = 0.0, dxs = 0.0;
    for (int a = 0; a < TypeParam::width; ++a) {
      xs += w[a] * (base + a) * h;
      dxs += dw[a] * (base + a);
    }
    EXPECT_NEAR(xs, s * h, 1e-13);
    EXPECT_NEAR(dxs, 1.0, 1e-13);
  }
}

TEST(QuadraticBSpline, PointOnNodeHasSymmetricWeights) {
  std::array<double, 3> w, dw;
  const int base = mpm::QuadraticBSpline::stencil(4.0, w, dw);
  EXPECT_EQ(base, 3);
  EXPECT_DOUBLE_EQ(w[0], 0.125);
  EXPECT_DOUBLE_EQ(w[1], 0.75);
  EXPECT_DOUBLE_EQ(w[2], 0.125);
  EXPECT_DOUBLE_EQ(dw[1], 0.0);
  EXPECT_DOUBLE_EQ(dw[0], -dw[2]);
}

TEST(QuadraticBSpline, PointOnCellFaceSplitsBetweenTwoNodes) {
  std::array<double, 3> w, dw;
  const int base = mpm::QuadraticBSpline::stencil(4.5, w, dw);
  EXPECT_EQ(base, 4);
  EXPECT_DOUBLE_EQ(w[0], 0.5);
  EXPECT_DOUBLE_EQ(w[1], 0.5);
  EXPECT_DOUBLE_EQ(w[2], 0.0);
}

TEST(LinearHat, PointOnNodeIsInterpolatory) {
  std::array<double, 2> w, dw;
  const int base = mpm::LinearHat::stencil(4.0, w, dw);
  EXPECT_EQ(base, 4);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[1], 0.0);
}

// The stencil's gradient is the derivative of its weight: central differences agree to O(eps^2).
TEST(Stencil3, GradientMatchesFiniteDifferenceOfWeights) {
  const double origin[3] = {0.0, 0.0, 0.0};
  const double h = 0.2;
  const double x[3] = {0.537, 0.911, 1.263};
  const double eps = 1e-6;
  mpm::Stencil3<mpm::QuadraticBSpline> st(x, origin, h);
  for (int d = 0; d < 3; ++d) {
    double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
    xp[d] += eps;
    xm[d] -= eps;
    mpm::Stencil3<mpm::QuadraticBSpline> sp(xp, origin, h), sm(xm, origin, h);
    ASSERT_EQ(sp.base, st.base);
    ASSERT_EQ(sm.base, st.base);
    for (int n = 0; n < st.size; ++n)
      EXPECT_NEAR(st.gradient[n][d], (sp.weight[n] - sm.weight[n]) / (2 * eps), 1e-7);
  }
}

}  // namespace
