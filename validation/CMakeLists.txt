# Validation drivers of the MPM library (run on purpose, never in tests; built so that they keep compiling).
add_executable(continuum_orifice clogging/continuum_orifice.cpp)
target_link_libraries(continuum_orifice PRIVATE mpm_module liggghts_hybrid_warnings)
set_target_properties(continuum_orifice PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
target_compile_options(continuum_orifice PRIVATE -O2)
