/// Continuum laws for dry granular media: Hencky elasticity and Drucker-Prager plasticity with an SVD
/// return mapping (Klar et al. 2016), zero stress in tension, optional cohesion, hardening and volume
/// correction (Tampubolon et al. 2017), and the exact inverse stress -> elastic state.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mpm {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// F = U diag(sigma) V^T with U, V proper rotations. sigma(2) may be negative for an inverted F.
void svd3(const Mat3 &F, Mat3 &U, Vec3 &sigma, Mat3 &V);

struct DruckerPragerParams {
  double youngs = 0.0;               ///< Young's modulus E [Pa], > 0
  double poisson = 0.3;              ///< Poisson's ratio nu, in (-1, 0.5)
  double density = 0.0;              ///< continuum (bulk) density [kg/m^3], > 0
  double friction_angle_deg = 30.0;  ///< internal friction angle phi [deg], in [0, 90); unused when hardening
  double cohesion = 0.0;             ///< Mohr-Coulomb cohesion c [Pa], >= 0; the cone's apex is at c cot(phi)
  bool hardening = false;            ///< phi(q) = h0 + (h1 q - h3) exp(-h2 q) [deg], q = accumulated plastic shear
  double h0 = 35.0, h1 = 9.0, h2 = 0.2, h3 = 10.0;
  bool volume_correction = false;    ///< Tampubolon et al. 2017: remembers volume gained at the cone tip
  /// Rate dependence, the mu(I) law of Jop et al. 2006 in plane-shear coefficients: the cone's friction
  /// at a point is mu(I) = mu_s + (mu_limit - mu_s) I / (I0 + I), I = gdot d / sqrt(p / rho_s) its
  /// inertial number (gdot = sqrt(2 D':D'), p the mean pressure), with mu_s the plane-shear coefficient of
  /// friction_angle_deg. Not with hardening or cohesion.
  bool inertial = false;
  double mu_limit = 0.0;             ///< mu at I -> inf, >= mu_s, < sqrt(3)
  double inertial_i0 = 0.0;          ///< I0, > 0
  double grain_diameter = 0.0;       ///< d [m], > 0
  double grain_density = 0.0;        ///< rho_s [kg/m^3], the grains' material (not the bulk), > 0

  /// Throws ParameterError naming the first parameter out of range.
  void validate() const;
};

/// The friction angle [deg] of Klar et al.'s cone at which steady plane (simple) shear yields with
/// shear stress over normal stress on the shear plane equal to mu: the macroscopic friction coefficient a
/// DEM shear test measures. There the deviator lies in the shear plane with equal normal stresses, so
/// |s| = sqrt(2) tau, p = sigma_n, and the cone |s| = 3 alpha p gives mu = 2 sqrt(3) sin(phi) /
/// (3 - sin(phi)), that is sin(phi) = 3 mu / (2 sqrt(3) + mu). Throws ParameterError unless
/// 0 <= mu < sqrt(3) (phi below 90 deg).
double friction_angle_for_plane_shear_deg(double mu);
/// The inverse: the plane-shear coefficient 2 sqrt(3) sin(phi) / (3 - sin(phi)) of friction angle phi [deg].
double plane_shear_friction(double phi_deg);

/// Which branch of the return mapping applied.
enum class ReturnCase { Elastic, Cone, Tip };

class DruckerPrager {
 public:
  explicit DruckerPrager(const DruckerPragerParams &p);

  const DruckerPragerParams &params() const { return p_; }
  double mu() const { return mu_; }
  double lambda() const { return lambda_; }
  double bulk_modulus() const { return lambda_ + 2.0 * mu_ / 3.0; }
  /// P-wave speed sqrt((lambda + 2 mu)/rho) [m/s].
  double wave_speed() const;

  /// Friction angle [deg] at hardening state q.
  double friction_angle_deg(double q) const;
  /// Klar et al.'s cone coefficient alpha = sqrt(2/3) 2 sin(phi) / (3 - sin(phi)).
  double alpha(double q) const;
  /// With params().inertial: the plane-shear coefficient mu(I) at shear rate gdot = sqrt(2 D':D') [1/s]
  /// and mean pressure p [Pa] (p <= 0: mu_limit), and the cone coefficient alpha of it.
  double inertial_friction(double gdot, double pressure) const;
  double alpha_at_rate(double gdot, double pressure) const;

  /// Hencky strain energy density per reference volume, psi = mu |eps|^2 + lambda/2 (tr eps)^2.
  double energy(const Mat3 &F) const;
  /// First Piola-Kirchhoff stress dpsi/dF.
  Mat3 first_piola(const Mat3 &F) const;
  /// Kirchhoff stress tau = P F^T = U (2 mu eps + lambda tr(eps) I) U^T.
  Mat3 kirchhoff(const Mat3 &F) const;
  /// Cauchy stress tau / det F.
  Mat3 cauchy(const Mat3 &F) const;

  /// Projects the elastic trial F onto the admissible set in place. q grows by the plastic shear
  /// increment; vc is the volume-correction state (untouched unless volume_correction is on).
  ReturnCase project(Mat3 &F, double &q, double &vc) const { return project(F, q, vc, nullptr); }
  /// As project(), and writes the Kirchhoff stress of the projected F to *tau (one SVD for both).
  ReturnCase project(Mat3 &F, double &q, double &vc, Mat3 *tau) const {
    return project_with_alpha(F, q, vc, tau, alpha(q));
  }
  /// As project(), on a cone of coefficient alpha instead of alpha(q) (alpha_at_rate(), for mu(I)).
  ReturnCase project_with_alpha(Mat3 &F, double &q, double &vc, Mat3 *tau, double alpha) const;

  /// The same projection through the SVD of F, valid at any strain. project() uses it above
  /// |F F^T - I| = 0.05 and its own series form (same result to ~1e-12) below.
  ReturnCase project_svd(Mat3 &F, double &q, double &vc, Mat3 *tau) const {
    return project_svd_with_alpha(F, q, vc, tau, alpha(q));
  }
  ReturnCase project_svd_with_alpha(Mat3 &F, double &q, double &vc, Mat3 *tau, double alpha) const;

  /// Inverse of the law: the symmetric elastic stretch whose Cauchy stress is sigma (after projecting
  /// sigma onto the yield surface at hardening state q when it lies outside). *projected tells which.
  /// With mu(I) the surface is that of mu_limit, the largest friction any rate gives: a state the
  /// grains carried while flowing is kept, and the first return mapping applies its rate.
  Mat3 elastic_state_from_cauchy(const Mat3 &sigma, double q, bool *projected = nullptr) const;
  /// Inverse of Hencky elasticity alone (no yield surface): the symmetric stretch with Cauchy stress sigma.
  /// Throws ParameterError for a mean tension no elastic state can carry.
  Mat3 hencky_stretch_from_cauchy(const Mat3 &sigma) const;

 private:
  double apex_trace(double q) const;  ///< strain trace of the cone apex, c cot(phi) / K
  /// Symmetric stretch exp(eps) in frame Q whose principal Kirchhoff stresses are t.
  Mat3 stretch_from_principal_kirchhoff(const Mat3 &Q, const Vec3 &t) const;

  DruckerPragerParams p_;
  double mu_, lambda_;
  double alpha_const_;     ///< alpha without hardening (sin() once, not per point and step)
  double mu_static_ = 0.0;   ///< with mu(I): mu_s, the plane-shear coefficient of friction_angle_deg
  double alpha_limit_ = 0.0;  ///< with mu(I): alpha of mu_limit
  double apex_trace_const_;  ///< strain trace of the cone apex without hardening
};

}  // namespace mpm
