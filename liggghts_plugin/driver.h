#pragma once

#include "style_registry.h"

namespace liggghts_hybrid {

/// The stock LIGGGHTS main program plus one step: the table's styles are installed into the new
/// instance before the input is read. Every command-line flag goes to the LAMMPS constructor unchanged.
int run_liggghts(int argc, char **argv, const StyleTable &styles);

}  // namespace liggghts_hybrid
