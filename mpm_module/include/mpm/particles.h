/// Material point state, as views over host-owned arrays, plus an owning store for standalone use.
#pragma once

#include <cstddef>
#include <vector>

#include "mpm/views.h"

namespace mpm {

/// Per-point state. mass and volume0 are the material's full values; `weight` (optional, default 1) is the
/// share the continuum carries in a hybrid zone and scales mass, momentum and stress in every transfer.
struct ParticleViews {
  std::size_t count = 0;
  Vec3View x;                     ///< position [m]
  Vec3View v;                     ///< velocity [m/s]
  ScalarView mass;                ///< [kg]
  ScalarView volume0;             ///< reference (undeformed) volume [m^3]; current volume = det(F) volume0
  Mat3View F;                     ///< elastic deformation gradient
  Mat3View C;                     ///< APIC affine velocity matrix [1/s]
  Mat3View tau;                   ///< Kirchhoff stress of F after the last return mapping [Pa]
  ScalarView hardening;           ///< accumulated plastic shear q (Drucker-Prager hardening variable)
  ScalarView volume_correction;   ///< log-volume correction of Tampubolon et al. 2017
  ScalarView weight;              ///< continuum share w in [0,1] (optional)

  double w(std::size_t i) const { return weight.valid() ? *weight[i] : 1.0; }
};

/// Owning structure-of-arrays store: one contiguous array per field, compatible with ParticleViews.
class ParticleStore {
 public:
  static constexpr int kRecord = 3 + 3 + 1 + 1 + 9 + 9 + 9 + 1 + 1 + 1 + 1;  ///< doubles per point (packing)

  std::size_t size() const { return mass_.size(); }
  void reserve(std::size_t n);

  /// Adds an undeformed, stress-free point (F = I, C = 0, tau = 0) with an identifier. Returns its index.
  std::size_t add(const double x[3], const double v[3], double mass, double volume0, double weight = 1.0,
                  long id = -1);
  long id(std::size_t i) const { return static_cast<long>(id_[i]); }
  /// Removes point i by moving the last point into its slot (O(1); order is not kept).
  void remove(std::size_t i);

  /// Packs point i into kRecord doubles / appends a point from them (migration between ranks).
  void pack(std::size_t i, double *buf) const;
  void unpack_append(const double *buf);

  ParticleViews views();

 private:
  std::vector<double> x_, v_, mass_, volume0_, F_, C_, tau_, q_, vc_, w_, id_;
};

}  // namespace mpm
