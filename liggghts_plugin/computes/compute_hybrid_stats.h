// compute ID group hybrid/stats COUPLER
// Global vector of the coupler's diagnostics for thermo_style (counts and masses of DEM, hybrid and
// continuum elements, total momentum, last conversion, coupled grains, timings, wall force). The group
// is ignored: the totals are over all atoms. See doc/compute_hybrid_stats.md.
#pragma once

#include <string>

#include "compute.h"

namespace liggghts_hybrid {

class FixHybridCoupling;

class ComputeHybridStats : public LAMMPS_NS::Compute {
 public:
  ComputeHybridStats(LAMMPS_NS::LAMMPS *lmp, int &iarg, int narg, char **arg);
  ~ComputeHybridStats() override;
  void init() override;
  void compute_vector() override;

 private:
  std::string coupler_id_;
  FixHybridCoupling *coupler_ = nullptr;
};

}  // namespace liggghts_hybrid
