// C entry points of libliggghts_hybrid.so, for ctypes (python/liggghts_hybrid) and other hosts.
// Commands, files and data extraction go through libliggghts's own library.h functions (lammps_command,
// lammps_extract_*), which this library re-exports through its link dependency.
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

/// Registers the plugin's styles into an existing LIGGGHTS instance (a `LAMMPS *` as from lammps_open).
/// Returns the number of styles added.
int liggghts_hybrid_register(void *lmp);

/// Initialises MPI if nobody has yet, opens a LIGGGHTS instance on MPI_COMM_WORLD with the given
/// command-line arguments (argv[0] is the program name), and registers the plugin's styles into it.
void *liggghts_hybrid_open(int argc, char **argv);

/// Deletes an instance from liggghts_hybrid_open.
void liggghts_hybrid_close(void *lmp);

/// Finalises MPI if it was initialised and not yet finalised. Call once, at exit.
void liggghts_hybrid_finalize(void);

/// Plugin version, e.g. "0.1.0".
const char *liggghts_hybrid_version(void);

/// The registered style names, as printed at start-up ("fix a, compute b" or "none").
const char *liggghts_hybrid_styles(void);

/// This process's rank in MPI_COMM_WORLD and the world size (0 and 1 before MPI is initialised).
int liggghts_hybrid_rank(void);
int liggghts_hybrid_nprocs(void);

#ifdef __cplusplus
}
#endif
