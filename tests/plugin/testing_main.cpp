// liggghts-hybrid-testing: liggghts-hybrid plus test-only styles, installed through the same table.
#include <cstdlib>

#include "driver.h"
#include "fix_test_step_counter.h"

int main(int argc, char **argv) {
  liggghts_hybrid::StyleTable styles = liggghts_hybrid::plugin_styles();
  styles.add_fix("test/step_counter",
                 &liggghts_hybrid::make_fix<liggghts_hybrid_testing::FixTestStepCounter>);
  // Lets a test check that a name LIGGGHTS already has is refused at start-up.
  if (std::getenv("LH_TEST_REGISTER_STOCK_NAME"))
    styles.add_fix(std::getenv("LH_TEST_REGISTER_STOCK_NAME"),
                   &liggghts_hybrid::make_fix<liggghts_hybrid_testing::FixTestStepCounter>);
  return liggghts_hybrid::run_liggghts(argc, argv, styles);
}
