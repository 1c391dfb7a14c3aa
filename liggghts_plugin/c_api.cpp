#include "c_api.h"

#include <mpi.h>

#include <string>

#include "lammps.h"
#include "style_registry.h"

using liggghts_hybrid::plugin_styles;

extern "C" {

int liggghts_hybrid_register(void *lmp) {
  return plugin_styles().install(static_cast<LAMMPS_NS::LAMMPS *>(lmp));
}

void *liggghts_hybrid_open(int argc, char **argv) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) MPI_Init(nullptr, nullptr);
  auto *lmp = new LAMMPS_NS::LAMMPS(argc, argv, MPI_COMM_WORLD);
  plugin_styles().install(lmp);
  return lmp;
}

void liggghts_hybrid_close(void *lmp) { delete static_cast<LAMMPS_NS::LAMMPS *>(lmp); }

void liggghts_hybrid_finalize(void) {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Finalize();
}

const char *liggghts_hybrid_version(void) { return liggghts_hybrid::version(); }

const char *liggghts_hybrid_styles(void) {
  static const std::string names = plugin_styles().summary();
  return names.c_str();
}

int liggghts_hybrid_rank(void) {
  int initialized = 0, rank = 0;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int liggghts_hybrid_nprocs(void) {
  int initialized = 0, size = 1;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

}  // extern "C"
