/// Four doubles that the compiler keeps in vector registers: the transfers update a grid node's
/// (mass, momentum), (force, pad) and (velocity, next slot) as one. With AVX it is a GCC/Clang vector
/// of four (one register); without, a plain struct, which SSE2 handles better than a split vector.
/// Kept inside functions (never passed across a non-inlined call).
#pragma once

#include <cstring>

namespace mpm {

#if defined(__AVX__)
typedef double Lane4 __attribute__((vector_size(4 * sizeof(double))));
#else
struct Lane4 {
  double l[4];
  Lane4 &operator+=(const Lane4 &o) {
    for (int i = 0; i < 4; ++i) l[i] += o.l[i];
    return *this;
  }
};
inline Lane4 operator+(Lane4 a, const Lane4 &b) { return a += b; }
inline Lane4 operator-(const Lane4 &a, const Lane4 &b) {
  Lane4 r;
  for (int i = 0; i < 4; ++i) r.l[i] = a.l[i] - b.l[i];
  return r;
}
inline Lane4 operator*(double s, const Lane4 &a) {
  Lane4 r;
  for (int i = 0; i < 4; ++i) r.l[i] = s * a.l[i];
  return r;
}
#endif

inline Lane4 load_lanes(const double *p) {
  Lane4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store_lanes(double *p, const Lane4 &v) { std::memcpy(p, &v, sizeof v); }
inline double lane(const Lane4 &v, int i) {
  double d[4];
  std::memcpy(d, &v, sizeof d);
  return d[i];
}

}  // namespace mpm
