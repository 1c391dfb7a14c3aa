#include "mpm/boundary.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "mpm/errors.h"

namespace mpm {

using Eigen::Vector3d;

HalfSpace::HalfSpace(const Vector3d &point, const Vector3d &normal) : point_(point) {
  const double n = normal.norm();
  if (!(n > 0)) throw ParameterError("half-space normal length", n, "(0, inf)");
  normal_ = normal / n;
}

double HalfSpace::distance(const Vector3d &x, Vector3d &normal) const {
  normal = normal_;
  return (x - point_).dot(normal_);
}

AxisCylinder::AxisCylinder(int axis, const double centre[2], double radius, bool material_inside)
    : axis_(axis), u_((axis + 1) % 3), v_((axis + 2) % 3), radius_(radius), inside_(material_inside) {
  if (axis < 0 || axis > 2) throw ParameterError("cylinder axis", axis, "{0, 1, 2}");
  if (!(radius > 0)) throw ParameterError("cylinder radius", radius, "(0, inf)");
  // centre is given in increasing coordinate order; u_, v_ follow the axis cyclically
  const int lo = std::min(u_, v_);
  cu_ = u_ == lo ? centre[0] : centre[1];
  cv_ = v_ == lo ? centre[0] : centre[1];
}

double AxisCylinder::distance(const Vector3d &x, Vector3d &normal) const {
  const double du = x[u_] - cu_, dv = x[v_] - cv_;
  const double rho = std::sqrt(du * du + dv * dv);
  normal.setZero();
  if (rho > 0.0) {
    normal[u_] = du / rho;
    normal[v_] = dv / rho;
  } else {
    normal[u_] = 1.0;  // on the axis: any radial direction
  }
  if (inside_) {
    normal = -normal;
    return radius_ - rho;
  }
  return rho - radius_;
}

Vector3d Wall::constrain(const Vector3d &v, const Vector3d &n) const {
  const Vector3d rel = v - velocity;
  if (contact == WallContact::Sticky) return velocity;
  const double vn = rel.dot(n);
  if (vn >= 0.0) return v;  // separating: the wall does not pull
  Vector3d vt = rel - vn * n;
  if (contact == WallContact::Coulomb) {
    const double vt_norm = vt.norm();
    // The impulse that removes the approach speed |vn| allows friction to remove up to mu |vn|.
    if (vt_norm <= friction * (-vn))
      vt.setZero();
    else
      vt *= 1.0 - friction * (-vn) / vt_norm;
  }
  return velocity + vt;
}

// ------------------------------------------------------------------------------------------- triangles
namespace {

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
// Which part of the triangle holds the closest point: the face, an edge (ab, bc, ca) or a vertex.
enum class Feature { Face, EdgeAB, EdgeBC, EdgeCA, VertexA, VertexB, VertexC };

Vector3d closest_on_triangle(const Vector3d &p, const Vector3d &a, const Vector3d &b, const Vector3d &c,
                             Feature &where) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  where = Feature::VertexA;
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  where = Feature::VertexB;
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  where = Feature::EdgeAB;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  where = Feature::VertexC;
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  where = Feature::EdgeCA;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  where = Feature::EdgeBC;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  // Inside the face; a point on an edge up to round-off counts as on that edge (a lattice node above an
  // orifice's rim must see the rim, whichever triangle is asked first).
  const double denom = 1.0 / (va + vb + vc), v = vb * denom, w = vc * denom, u = 1.0 - v - w;
  constexpr double on_edge = 1e-9;
  where = w < on_edge ? Feature::EdgeAB : u < on_edge ? Feature::EdgeBC : v < on_edge ? Feature::EdgeCA : Feature::Face;
  return a + ab * v + ac * w;
}

// The rim of an open surface: edges that belong to one triangle only, and their vertices. Vertices are
// matched after rounding to 1e-9 of the mesh's size (STL repeats every vertex in each triangle).
class OpenRim {
 public:
  OpenRim(const std::vector<double> &tri, double size) : quantum_(1e-9 * std::max(size, 1e-300)) {
    const std::size_t ntri = tri.size() / 9;
    ids_.resize(3 * ntri);
    for (std::size_t t = 0; t < ntri; ++t)
      for (int v = 0; v < 3; ++v) {
        const double *x = &tri[9 * t + 3 * v];
        const std::array<long long, 3> key = {std::llround(x[0] / quantum_), std::llround(x[1] / quantum_),
                                              std::llround(x[2] / quantum_)};
        ids_[3 * t + v] = vertex_.emplace(key, static_cast<long>(vertex_.size())).first->second;
      }
    for (std::size_t t = 0; t < ntri; ++t)
      for (int e = 0; e < 3; ++e) ++edge_use_[edge(t, e)];
    for (const auto &kv : edge_use_)
      if (kv.second == 1) {
        rim_vertex_.insert(kv.first.first);
        rim_vertex_.insert(kv.first.second);
      }
  }
  /// True when the closest point, on `where` of triangle t, lies on the rim.
  bool on_rim(std::size_t t, Feature where) const {
    switch (where) {
      case Feature::Face: return false;
      case Feature::EdgeAB: return edge_use_.at(edge(t, 0)) == 1;
      case Feature::EdgeBC: return edge_use_.at(edge(t, 1)) == 1;
      case Feature::EdgeCA: return edge_use_.at(edge(t, 2)) == 1;
      case Feature::VertexA: return rim_vertex_.count(ids_[3 * t]) > 0;
      case Feature::VertexB: return rim_vertex_.count(ids_[3 * t + 1]) > 0;
      case Feature::VertexC: return rim_vertex_.count(ids_[3 * t + 2]) > 0;
    }
    return false;
  }

 private:
  std::pair<long, long> edge(std::size_t t, int e) const {
    const long u = ids_[3 * t + e], v = ids_[3 * t + (e + 1) % 3];
    return {std::min(u, v), std::max(u, v)};
  }
  double quantum_;
  std::map<std::array<long long, 3>, long> vertex_;
  std::vector<long> ids_;
  std::map<std::pair<long, long>, int> edge_use_;
  std::set<long> rim_vertex_;
};

}  // namespace

TriangleSoupDistance::TriangleSoupDistance(const std::vector<double> &tri, double spacing, double band)
    : spacing_(spacing), band_(band) {
  if (tri.empty() || tri.size() % 9 != 0)
    throw ParameterError("triangle soup size (doubles)", static_cast<double>(tri.size()), "a positive multiple of 9");
  if (!(spacing > 0)) throw ParameterError("distance-field spacing", spacing, "(0, inf)");
  if (!(band >= spacing)) throw ParameterError("distance-field band", band, "[spacing, inf)");
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  const std::size_t ntri = tri.size() / 9;
  for (std::size_t t = 0; t < ntri; ++t)
    for (int v = 0; v < 3; ++v) {
      const Vector3d p(tri[9 * t + 3 * v], tri[9 * t + 3 * v + 1], tri[9 * t + 3 * v + 2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  lo_ = lo - Vector3d::Constant(band + spacing);
  for (int d = 0; d < 3; ++d) n_[d] = static_cast<long>(std::ceil((hi[d] - lo[d] + 2 * (band + spacing)) / spacing)) + 1;
  phi_.assign(static_cast<std::size_t>(n_[0] * n_[1] * n_[2]), static_cast<float>(band));
  std::vector<float> unsigned_best(phi_.size(), std::numeric_limits<float>::max());

  const OpenRim rim(tri, (hi - lo).norm());
  const long reach = static_cast<long>(std::ceil(band / spacing));
  for (std::size_t t = 0; t < ntri; ++t) {
    const Vector3d a(&tri[9 * t]), b(&tri[9 * t + 3]), c(&tri[9 * t + 6]);
    Vector3d fn = (b - a).cross(c - a);
    const double area2 = fn.norm();
    if (area2 == 0) continue;  // degenerate triangle: no face
    fn /= area2;
    const Vector3d tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
    long i0[3], i1[3];
    for (int d = 0; d < 3; ++d) {
      i0[d] = std::max(0L, static_cast<long>(std::floor((tlo[d] - lo_[d]) / spacing)) - reach);
      i1[d] = std::min(n_[d] - 1, static_cast<long>(std::ceil((thi[d] - lo_[d]) / spacing)) + reach);
    }
    for (long i = i0[0]; i <= i1[0]; ++i)
      for (long j = i0[1]; j <= i1[1]; ++j)
        for (long k = i0[2]; k <= i1[2]; ++k) {
          const Vector3d p = lo_ + spacing * Vector3d(double(i), double(j), double(k));
          Feature where;
          const Vector3d q = closest_on_triangle(p, a, b, c, where);
          const double dist = (p - q).norm();
          if (dist > band) continue;
          const std::size_t idx = static_cast<std::size_t>((i * n_[1] + j) * n_[2] + k);
          if (dist < unsigned_best[idx]) {
            unsigned_best[idx] = static_cast<float>(dist);
            // Sign from the closest face's normal. Near an edge the offset p - q is not along a single
            // face normal; the sign of the dot product is still that face's side. Past the rim of an
            // open surface (an orifice, the open top of a silo wall) nothing is behind a face: the
            // material may pass there, so the distance stays positive.
            const double side = (p - q).dot(fn);
            phi_[idx] = static_cast<float>(side >= 0 || rim.on_rim(t, where) ? dist : -dist);
          }
        }
  }
}

double TriangleSoupDistance::sample(long i, long j, long k) const {
  if (i < 0 || j < 0 || k < 0 || i >= n_[0] || j >= n_[1] || k >= n_[2]) return band_;
  return phi_[static_cast<std::size_t>((i * n_[1] + j) * n_[2] + k)];
}

double TriangleSoupDistance::interpolate(const Vector3d &x, Vector3d *gradient) const {
  const Vector3d s = (x - lo_) / spacing_;
  const long i = static_cast<long>(std::floor(s[0])), j = static_cast<long>(std::floor(s[1])),
             k = static_cast<long>(std::floor(s[2]));
  const double fx = s[0] - i, fy = s[1] - j, fz = s[2] - k;
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = sample(i + a, j + b, k + d);
  auto lerp = [](double u, double v, double f) { return u + (v - u) * f; };
  const double phi = lerp(lerp(lerp(c[0][0][0], c[0][0][1], fz), lerp(c[0][1][0], c[0][1][1], fz), fy),
                          lerp(lerp(c[1][0][0], c[1][0][1], fz), lerp(c[1][1][0], c[1][1][1], fz), fy), fx);
  if (gradient) {  // of the trilinear interpolant
    const double gx = lerp(lerp(c[1][0][0], c[1][0][1], fz), lerp(c[1][1][0], c[1][1][1], fz), fy) -
                      lerp(lerp(c[0][0][0], c[0][0][1], fz), lerp(c[0][1][0], c[0][1][1], fz), fy);
    const double gy = lerp(lerp(c[0][1][0], c[0][1][1], fz), lerp(c[1][1][0], c[1][1][1], fz), fx) -
                      lerp(lerp(c[0][0][0], c[0][0][1], fz), lerp(c[1][0][0], c[1][0][1], fz), fx);
    const double gz = lerp(lerp(c[0][0][1], c[0][1][1], fy), lerp(c[1][0][1], c[1][1][1], fy), fx) -
                      lerp(lerp(c[0][0][0], c[0][1][0], fy), lerp(c[1][0][0], c[1][1][0], fy), fx);
    *gradient = Vector3d(gx, gy, gz);
  }
  return phi;
}

double TriangleSoupDistance::distance(const Vector3d &x, Vector3d &normal) const {
  const double phi = interpolate(x, &normal);
  // On or near the surface the one-sided gradient of a cell can point the wrong way: at a node on the
  // rim of an orifice it points up (the plate's side) and would stop material from falling past the
  // rim. There the normal is the central difference over one sample spacing, which at the rim points
  // into the opening and at a face along its normal.
  if (phi < spacing_) {
    const double hs = 0.5 * spacing_;
    for (int d = 0; d < 3; ++d) {
      Vector3d e = Vector3d::Zero();
      e[d] = hs;
      normal[d] = interpolate(x + e, nullptr) - interpolate(x - e, nullptr);
    }
  }
  const double gn = normal.norm();
  if (gn > 0) normal /= gn;
  return phi;
}

}  // namespace mpm
