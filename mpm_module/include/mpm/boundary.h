/// Grid boundary conditions: where a node lies inside a wall (signed distance <= 0), its velocity
/// relative to the wall is made sticky, slip (no penetration) or Coulomb-frictional.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mpm {

enum class WallContact { Sticky, Slip, Coulomb };

/// Geometry of a wall: signed distance, positive on the material's side, and its outward normal.
class WallGeometry {
 public:
  virtual ~WallGeometry() = default;
  /// Signed distance of x from the wall at rest; writes the unit normal pointing into the material.
  virtual double distance(const Eigen::Vector3d &x, Eigen::Vector3d &normal) const = 0;
};

/// The half-space {(x - point) . normal <= 0} is wall; normal points into the material.
class HalfSpace : public WallGeometry {
 public:
  HalfSpace(const Eigen::Vector3d &point, const Eigen::Vector3d &normal);
  double distance(const Eigen::Vector3d &x, Eigen::Vector3d &normal) const override;

 private:
  Eigen::Vector3d point_, normal_;
};

/// An infinite circular cylinder along a coordinate axis. `material_inside`: the material fills the
/// cylinder (a silo wall); otherwise it surrounds it (an obstacle).
class AxisCylinder : public WallGeometry {
 public:
  /// axis 0, 1 or 2; centre = the axis's position in the other two coordinates, in increasing order.
  AxisCylinder(int axis, const double centre[2], double radius, bool material_inside);
  double distance(const Eigen::Vector3d &x, Eigen::Vector3d &normal) const override;

 private:
  int axis_, u_, v_;
  double cu_, cv_, radius_;
  bool inside_;
};

/// Narrow-band signed distance of a closed or open triangle soup, sampled on its own grid (spacing
/// `spacing`, band half-width `band`). Triangle winding gives the material side: counter-clockwise
/// seen from the material. Outside the band the distance is +band (no constraint).
class TriangleSoupDistance : public WallGeometry {
 public:
  /// vertices: 9 doubles per triangle (v0, v1, v2).
  TriangleSoupDistance(const std::vector<double> &triangles, double spacing, double band);
  double distance(const Eigen::Vector3d &x, Eigen::Vector3d &normal) const override;
  std::size_t samples() const { return phi_.size(); }

 private:
  double sample(long i, long j, long k) const;
  double interpolate(const Eigen::Vector3d &x, Eigen::Vector3d *gradient) const;
  double spacing_, band_;
  Eigen::Vector3d lo_;
  long n_[3];
  std::vector<float> phi_;  ///< +band where no triangle is within the band
};

/// A wall: geometry, contact law and a prescribed rigid translation velocity.
struct Wall {
  std::shared_ptr<const WallGeometry> geometry;
  WallContact contact = WallContact::Slip;
  double friction = 0.0;                               ///< Coulomb coefficient (contact Coulomb)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< the wall moves as x(t) = x(0) + shift + velocity t
  /// Displacement at t = 0. A host that moves the wall itself (a translating mesh whose velocity may
  /// change) sets velocity and shift every step, and sets moved_by_host.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  bool moved_by_host = false;

  /// Signed distance at time t (the geometry translated by shift + velocity t).
  double distance(const Eigen::Vector3d &x, double t, Eigen::Vector3d &normal) const {
    return geometry->distance(x - shift - velocity * t, normal);
  }
  /// The wall never moves: its distance field is the same at every step.
  bool at_rest() const { return !moved_by_host && velocity.isZero(); }
  /// Velocity v of a node inside the wall, made to obey the contact law.
  Eigen::Vector3d constrain(const Eigen::Vector3d &v, const Eigen::Vector3d &normal) const;
};

}  // namespace mpm
