// liggghts-hybrid: the stock LIGGGHTS executable with the plugin's styles registered.
#include "driver.h"

int main(int argc, char **argv) {
  return liggghts_hybrid::run_liggghts(argc, argv, liggghts_hybrid::plugin_styles());
}
