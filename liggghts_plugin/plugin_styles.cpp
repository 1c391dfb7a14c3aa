// Every style the plugin ships is listed here, and only here.
#include "style_registry.h"

#include "computes/compute_hybrid_stats.h"
#include "fixes/fix_hybrid_coupling.h"
#include "fixes/fix_mpm_material.h"

namespace liggghts_hybrid {

const StyleTable &plugin_styles() {
  static const StyleTable table = [] {
    StyleTable t;
    t.add_fix("mpm/material", &make_fix<FixMpmMaterial>);
    t.add_fix("hybrid/coupling", &make_fix<FixHybridCoupling>);
    t.add_compute("hybrid/stats", &make_compute<ComputeHybridStats>);
    return t;
  }();
  return table;
}

}  // namespace liggghts_hybrid
