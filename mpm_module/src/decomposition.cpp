#include "mpm/decomposition.h"

namespace mpm {

Decomposition make_brick_decomposition(MPI_Comm comm, const double boxlo[3], const double boxhi[3],
                                       const bool periodic[3], const int procgrid[3]) {
  int nprocs = 1;
  MPI_Comm_size(comm, &nprocs);
  int dims[3] = {0, 0, 0};
  if (procgrid)
    for (int d = 0; d < 3; ++d) dims[d] = procgrid[d];
  MPI_Dims_create(nprocs, 3, dims);
  // Periods on, as LIGGGHTS does; outer neighbours of non-periodic axes are replaced by MPI_PROC_NULL.
  int periods[3] = {1, 1, 1};
  MPI_Comm cart;
  MPI_Cart_create(comm, 3, dims, periods, 0, &cart);
  int rank, coords[3];
  MPI_Comm_rank(cart, &rank);
  MPI_Cart_coords(cart, rank, 3, coords);

  Decomposition dec;
  dec.comm = comm;
  for (int d = 0; d < 3; ++d) {
    dec.boxlo[d] = boxlo[d];
    dec.boxhi[d] = boxhi[d];
    dec.periodic[d] = periodic[d];
    const double len = boxhi[d] - boxlo[d];
    dec.sublo[d] = boxlo[d] + len * coords[d] / dims[d];
    dec.subhi[d] = coords[d] + 1 == dims[d] ? boxhi[d] : boxlo[d] + len * (coords[d] + 1) / dims[d];
    int lo, hi;
    MPI_Cart_shift(cart, d, 1, &lo, &hi);
    dec.at_lo[d] = coords[d] == 0;
    dec.at_hi[d] = coords[d] == dims[d] - 1;
    dec.neighbor[d][0] = (dec.at_lo[d] && !periodic[d]) ? MPI_PROC_NULL : lo;
    dec.neighbor[d][1] = (dec.at_hi[d] && !periodic[d]) ? MPI_PROC_NULL : hi;
  }
  // Ranks of cart equal ranks of comm (reorder = 0), so cart itself is not needed afterwards.
  MPI_Comm_free(&cart);
  return dec;
}

}  // namespace mpm
