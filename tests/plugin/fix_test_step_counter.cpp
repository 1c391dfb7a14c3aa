#include "fix_test_step_counter.h"

#include "error.h"

namespace liggghts_hybrid_testing {

FixTestStepCounter::FixTestStepCounter(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg)
    : LAMMPS_NS::Fix(lmp, narg, arg) {
  if (narg != 3) error->fix_error(FLERR, this, "takes no arguments");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
}

int FixTestStepCounter::setmask() { return LAMMPS_NS::FixConst::END_OF_STEP; }

void FixTestStepCounter::end_of_step() { ++calls_; }

double FixTestStepCounter::compute_scalar() { return static_cast<double>(calls_); }

}  // namespace liggghts_hybrid_testing
