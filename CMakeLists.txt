cmake_minimum_required(VERSION 3.25)
project(liggghts_hybrid VERSION 0.1.0
        DESCRIPTION "Hybrid DEM-MPM coupling plugin for LIGGGHTS 3.8"
        LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not allowed: use `cmake -S . -B build` (tools/build does).")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIGGGHTS_HYBRID_BUILD_TESTS "Build the test suite" ON)
option(LIGGGHTS_HYBRID_NATIVE_ARCH "Compile for this machine's CPU: the MPM transfers use AVX where it has it" ON)

# Every one of our translation units gets the same code-generation flags (the plugin and the tests
# share inline Eigen code with mpm_module). With AVX the transfers keep a node's four-double groups in
# one register: 1.6x the MPM throughput on this project's 2-core machine (doc/mpm_module.md).
if(LIGGGHTS_HYBRID_NATIVE_ARCH)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native LIGGGHTS_HYBRID_HAVE_MARCH_NATIVE)
  if(LIGGGHTS_HYBRID_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
# No contraction of a * b + c into fused multiply-adds: with them, Eigen's closed-form eigenvectors of
# nearly degenerate 3x3 matrices lose orthogonality (1.6e-9 instead of 1e-13, test Svd3.*).
add_compile_options(-ffp-contract=off)

find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "HDF5 found at ${HDF5_C_INCLUDE_DIRS} is serial; install libhdf5-openmpi-dev (tools/setup).")
endif()
find_package(LIGGGHTS REQUIRED)

# Warning flags for our own targets only (host headers are SYSTEM includes).
add_library(liggghts_hybrid_warnings INTERFACE)
target_compile_options(liggghts_hybrid_warnings INTERFACE -Wall -Wextra)

add_subdirectory(mpm_module)
add_subdirectory(liggghts_plugin)
add_subdirectory(benchmarks)
add_subdirectory(validation)

if(LIGGGHTS_HYBRID_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
