// liggghts-hybrid-testing: liggghts-hybrid plus test-only styles, installed through the same table.
#include "driver.h"
#include "fix_test_step_counter.h"

int main(int argc, char **argv) {
  liggghts_hybrid::StyleTable styles = liggghts_hybrid::plugin_styles();
  styles.add_fix("test/step_counter",
                 &liggghts_hybrid::make_fix<liggghts_hybrid_testing::FixTestStepCounter>);
  return liggghts_hybrid::run_liggghts(argc, argv, styles);
}
