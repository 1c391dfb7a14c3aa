# Benchmark drivers (timed on purpose, never in tests). The scripts beside this file run them.
add_executable(mpm_column_bench src/mpm_column_bench.cpp)
target_link_libraries(mpm_column_bench PRIVATE mpm_module liggghts_hybrid_warnings)
set_target_properties(mpm_column_bench PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
target_compile_options(mpm_column_bench PRIVATE -O3)
