/// The host's brick decomposition, as the module needs it: this rank's subdomain and its six face
/// neighbours. LIGGGHTS passes domain->sublo/subhi and comm->procneigh; standalone programs build one
/// with make_brick_decomposition.
#pragma once

#include <mpi.h>

namespace mpm {

struct Decomposition {
  MPI_Comm comm = MPI_COMM_WORLD;
  double sublo[3] = {0, 0, 0};  ///< owned region [sublo, subhi) of this rank
  double subhi[3] = {0, 0, 0};
  double boxlo[3] = {0, 0, 0};  ///< global box (periodic wrap)
  double boxhi[3] = {0, 0, 0};
  bool periodic[3] = {false, false, false};
  /// neighbor[d][0] below, [d][1] above along axis d; MPI_PROC_NULL at a non-periodic outer face.
  int neighbor[3][2] = {{MPI_PROC_NULL, MPI_PROC_NULL}, {MPI_PROC_NULL, MPI_PROC_NULL}, {MPI_PROC_NULL, MPI_PROC_NULL}};
  /// True where this rank's face lies on the global box (the wrap shift applies across it).
  bool at_lo[3] = {true, true, true};
  bool at_hi[3] = {true, true, true};
};

/// A uniform procgrid[0] x procgrid[1] x procgrid[2] brick of the box over comm (MPI_Dims_create when
/// a procgrid entry is 0), in the rank order of MPI_Cart_create.
Decomposition make_brick_decomposition(MPI_Comm comm, const double boxlo[3], const double boxhi[3],
                                       const bool periodic[3], const int procgrid[3] = nullptr);

}  // namespace mpm
