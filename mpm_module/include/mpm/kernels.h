/// Grid shape functions shared by MPM transfers and the DEM-MPM coupling (one kernel for both).
///
/// Nodes sit at x_i = origin + i h. A kernel gives, for a point x, the first node of its stencil and the
/// weights N_i(x) and derivatives dN_i/dx of the stencil's nodes. 3D weights are tensor products.
#pragma once

#include <array>
#include <cmath>

namespace mpm {

/// Quadratic B-spline: support 3 nodes, C1, the default kernel.
struct QuadraticBSpline {
  static constexpr int width = 3;

  /// Stencil of a point at grid coordinate s = (x - origin)/h. Writes N and dN/ds (per unit of s);
  /// returns the index of the first stencil node.
  static int stencil(double s, std::array<double, width> &w, std::array<double, width> &dw) {
    const int base = static_cast<int>(std::floor(s - 0.5));
    const double fx = s - base;  // in [0.5, 1.5)
    const double a = 1.5 - fx, b = fx - 1.0, c = fx - 0.5;
    w = {0.5 * a * a, 0.75 - b * b, 0.5 * c * c};
    dw = {-a, -2.0 * b, c};
    return base;
  }
};

/// Linear (tent) kernel: support 2 nodes, C0.
struct LinearHat {
  static constexpr int width = 2;

  static int stencil(double s, std::array<double, width> &w, std::array<double, width> &dw) {
    const int base = static_cast<int>(std::floor(s));
    const double fx = s - base;  // in [0, 1)
    w = {1.0 - fx, fx};
    dw = {-1.0, 1.0};
    return base;
  }
};

/// Tensor-product stencil of a point in 3D for kernel K: weights and gradients (per unit length).
template <class K>
struct Stencil3 {
  static constexpr int width = K::width;
  static constexpr int size = width * width * width;
  std::array<int, 3> base;
  std::array<double, size> weight;
  std::array<std::array<double, 3>, size> gradient;

  /// Node (a,b,c) of the stencil has flat index (a*width + b)*width + c.
  Stencil3(const double x[3], const double origin[3], double h) {
    std::array<std::array<double, width>, 3> w, dw;
    for (int d = 0; d < 3; ++d) base[d] = K::stencil((x[d] - origin[d]) / h, w[d], dw[d]);
    const double inv_h = 1.0 / h;
    int n = 0;
    for (int a = 0; a < width; ++a)
      for (int b = 0; b < width; ++b)
        for (int c = 0; c < width; ++c, ++n) {
          weight[n] = w[0][a] * w[1][b] * w[2][c];
          gradient[n] = {dw[0][a] * w[1][b] * w[2][c] * inv_h, w[0][a] * dw[1][b] * w[2][c] * inv_h,
                         w[0][a] * w[1][b] * dw[2][c] * inv_h};
        }
  }
};

}  // namespace mpm
