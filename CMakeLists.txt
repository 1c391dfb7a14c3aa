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

if(LIGGGHTS_HYBRID_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
