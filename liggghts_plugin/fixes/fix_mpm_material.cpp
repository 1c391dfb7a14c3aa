#include "fixes/fix_mpm_material.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "comm.h"
#include "deck_args.h"
#include "mpm/constitutive.h"
#include "mpm/errors.h"

namespace liggghts_hybrid {

FixMpmMaterial::FixMpmMaterial(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  DeckArgs a(lmp, std::string("fix ") + id + " mpm/material", narg, arg, 3);
  bool have_density = false, have_youngs = false, have_friction = false;
  while (!a.done()) {
    const std::string kw = a.keyword();
    if (kw == "density") {
      params_.density = a.real(kw, 0, 1e30, true);
      have_density = true;
    } else if (kw == "youngs") {
      params_.youngs = a.real(kw, 0, 1e30, true);
      have_youngs = true;
    } else if (kw == "poisson") {
      params_.poisson = a.real(kw, -1, 0.5, true, true);
    } else if (kw == "friction" || kw == "shear_friction") {
      if (have_friction) a.fail("keyword '" + kw + "': the friction is given twice ('friction' or 'shear_friction', once)");
      if (kw == "friction") {
        params_.friction_angle_deg = a.real(kw, 0, 90, false, true);
      } else {
        // the friction coefficient a plane-shear test of the grains measures (validation/simple_shear/shear_friction.py)
        const double mu = a.real(kw, 0, std::sqrt(3.0), false, true);
        params_.friction_angle_deg = mpm::friction_angle_for_plane_shear_deg(mu);
        if (comm->me == 0) {
          char line[200];
          std::snprintf(line, sizeof line, "fix %s mpm/material: shear_friction %g is a friction angle of %.4f deg\n", id,
                        mu, params_.friction_angle_deg);
          if (screen) std::fputs(line, screen);
          if (logfile) std::fputs(line, logfile);
        }
      }
      have_friction = true;
    } else if (kw == "cohesion") {
      params_.cohesion = a.real(kw, 0, 1e30);
    } else if (kw == "hardening") {
      // "hardening no" or "hardening h0 h1 h2 h3" (phi = h0 + (h1 q - h3) exp(-h2 q), degrees)
      const std::string peek = a.word(kw);
      if (peek == "no") {
        params_.hardening = false;
      } else {
        char *end = nullptr;
        params_.h0 = std::strtod(peek.c_str(), &end);
        if (end == peek.c_str() || *end != '\0') a.fail("keyword 'hardening' value '" + peek + "' is neither 'no' nor a number");
        params_.h1 = a.real(kw, -1e3, 1e3);
        params_.h2 = a.real(kw, 0, 1e6);
        params_.h3 = a.real(kw, -1e3, 1e3);
        params_.hardening = true;
      }
    } else if (kw == "inertial") {
      // "inertial MU_LIMIT I0 DIAMETER GRAIN_DENSITY": the friction (friction or shear_friction, as mu_s)
      // grows with the inertial number, mu(I) = mu_s + (MU_LIMIT - mu_s) I / (I0 + I) in plane-shear
      // coefficients (Jop et al. 2006)
      params_.mu_limit = a.real(kw, 0, std::sqrt(3.0), false, true);
      params_.inertial_i0 = a.real(kw, 0, 1e30, true);
      params_.grain_diameter = a.real(kw, 0, 1e30, true);
      params_.grain_density = a.real(kw, 0, 1e30, true);
      params_.inertial = true;
    } else if (kw == "volume_correction") {
      params_.volume_correction = a.yes_no(kw);
    } else {
      a.unknown(kw);
    }
  }
  if (!have_density) a.fail("keyword 'density' is required (continuum bulk density, kg/m^3)");
  if (!have_youngs) a.fail("keyword 'youngs' is required (Young's modulus, Pa)");
  if (!have_friction && !params_.hardening)
    a.fail("keyword 'friction' (friction angle, deg) or 'shear_friction' (plane-shear friction coefficient) is required");
  if (params_.inertial && params_.hardening) a.fail("keyword 'inertial' does not combine with 'hardening' (the friction is mu(I))");
  if (params_.inertial && params_.cohesion > 0.0) a.fail("keyword 'inertial' does not combine with 'cohesion' > 0");
  if (params_.inertial) {
    const double mu_s = mpm::plane_shear_friction(params_.friction_angle_deg);
    if (params_.mu_limit < mu_s) {
      char v[160];
      std::snprintf(v, sizeof v, "keyword 'inertial' value %g (mu at large I) is below the static friction %g", params_.mu_limit, mu_s);
      a.fail(v);
    }
  }
  try {
    params_.validate();
  } catch (const mpm::ParameterError &e) {
    a.fail(e.what());
  }
}

}  // namespace liggghts_hybrid
