// Test-only fix: counts its end_of_step calls and reports the count as its global scalar.
// It proves that a style installed through the registration table is created and called by LIGGGHTS.
#pragma once

#include "fix.h"

namespace liggghts_hybrid_testing {

class FixTestStepCounter : public LAMMPS_NS::Fix {
 public:
  FixTestStepCounter(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);
  int setmask() override;
  void end_of_step() override;
  double compute_scalar() override;

 private:
  long calls_ = 0;
};

}  // namespace liggghts_hybrid_testing
