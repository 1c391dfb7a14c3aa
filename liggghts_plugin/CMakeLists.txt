# Thin LIGGGHTS adapters. Everything here includes LIGGGHTS headers, which use `register`: C++14.
configure_file(version.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/liggghts_hybrid_version.h" @ONLY)

# The plugin proper: the registration table and every style. Shared, so that Python (ctypes) and the
# executables all install the very same table.
add_library(liggghts_hybrid SHARED
  style_registry.cpp
  plugin_styles.cpp
  driver.cpp
  c_api.cpp)
add_library(liggghts_hybrid::plugin ALIAS liggghts_hybrid)
set_target_properties(liggghts_hybrid PROPERTIES
  CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
  OUTPUT_NAME liggghts_hybrid
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(liggghts_hybrid PUBLIC
  "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(liggghts_hybrid
  PUBLIC LIGGGHTS::LIGGGHTS MPI::MPI_CXX
  PRIVATE liggghts_hybrid_warnings mpm_module)

add_executable(liggghts-hybrid main.cpp)
set_target_properties(liggghts-hybrid PROPERTIES CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
  RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set_target_properties(liggghts_hybrid PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
target_link_libraries(liggghts-hybrid PRIVATE liggghts_hybrid liggghts_hybrid_warnings)
