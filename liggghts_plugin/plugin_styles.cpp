// Every style the plugin ships is listed here, and only here.
#include "style_registry.h"

namespace liggghts_hybrid {

const StyleTable &plugin_styles() {
  static const StyleTable table = [] {
    StyleTable t;
    // Styles are added here as they land (fix mpm/..., fix hybrid/..., compute hybrid/...).
    return t;
  }();
  return table;
}

}  // namespace liggghts_hybrid
