# Host-independent MPM library: C++17, Eigen, MPI. No LIGGGHTS header may be included here.
add_library(mpm_module INTERFACE)
add_library(mpm::mpm_module ALIAS mpm_module)
target_include_directories(mpm_module INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_compile_features(mpm_module INTERFACE cxx_std_14)
target_link_libraries(mpm_module INTERFACE Eigen3::Eigen MPI::MPI_CXX)
