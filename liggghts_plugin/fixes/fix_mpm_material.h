// fix ID all mpm/material density RHO youngs E poisson NU friction PHI [cohesion C]
//                        [hardening no | h0 h1 h2 h3] [volume_correction yes|no]
// The continuum's Drucker-Prager/Hencky material. It holds parameters only; fix hybrid/coupling refers
// to it by id. See doc/fix_mpm_material.md.
#pragma once

#include "fix.h"
#include "mpm/constitutive.h"

namespace liggghts_hybrid {

class FixMpmMaterial : public LAMMPS_NS::Fix {
 public:
  FixMpmMaterial(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);
  int setmask() override { return 0; }
  const mpm::DruckerPragerParams &params() const { return params_; }

 private:
  mpm::DruckerPragerParams params_;
};

}  // namespace liggghts_hybrid
