/// Non-owning strided views: a host hands its own arrays (e.g. LIGGGHTS atom->x[0], stride 3, or a fix's
/// per-atom array) to the module without copying.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace mpm {

/// count records of `Width` doubles, record i starting at data + slot(i)*stride, where slot(i) = i, or
/// map[i] when the host's records of this kind are scattered among others (material points among the
/// grains of LIGGGHTS's atom arrays).
template <int Width>
struct StridedView {
  double *data = nullptr;
  std::ptrdiff_t stride = Width;
  const int *map = nullptr;

  StridedView() = default;
  StridedView(double *d, std::ptrdiff_t s = Width, const int *m = nullptr) : data(d), stride(s), map(m) {}

  double *operator[](std::size_t i) const {
    const std::ptrdiff_t slot = map ? map[i] : static_cast<std::ptrdiff_t>(i);
    return data + slot * stride;
  }
  bool valid() const { return data != nullptr; }
};

using ScalarView = StridedView<1>;
using Vec3View = StridedView<3>;
using Mat3View = StridedView<9>;  ///< row-major 3x3 per record

inline Eigen::Map<Eigen::Vector3d> vec3(const Vec3View &v, std::size_t i) { return Eigen::Map<Eigen::Vector3d>(v[i]); }
inline Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> mat3(const Mat3View &v, std::size_t i) {
  return Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v[i]);
}

}  // namespace mpm
