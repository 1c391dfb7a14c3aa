// Shared fixtures of the unit tests: granular materials and the unit cube on one rank.
#pragma once

#include <mpi.h>

#include <vector>

#include "mpm/constitutive.h"
#include "mpm/decomposition.h"
#include "mpm/oracle.h"

namespace test_fixtures {

/// A dry granular continuum: Young's modulus E [Pa], bulk density [kg/m^3], friction angle [deg], Poisson 0.3.
inline mpm::DruckerPragerParams granular(double youngs, double density, double friction_deg = 30.0) {
  mpm::DruckerPragerParams p;
  p.youngs = youngs;
  p.poisson = 0.3;
  p.density = density;
  p.friction_angle_deg = friction_deg;
  return p;
}

inline mpm::DruckerPragerParams soft_material() { return granular(1e5, 1000); }

inline mpm::Decomposition unit_cube_one_rank() {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const bool per[3] = {false, false, false};
  return mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, per);
}

/// Grains (x, v, mass, volume) and material points (x, v, mass) in plain arrays, viewed as the zone
/// oracle's input.
struct OracleElements {
  std::vector<double> x, v, m, vol, px, pv, pm;
  mpm::OracleInput input() {
    mpm::OracleInput in;
    in.grains = m.size();
    in.grain_x = mpm::Vec3View(x.data());
    in.grain_v = mpm::Vec3View(v.data());
    in.grain_mass = mpm::ScalarView(m.data());
    in.grain_volume = mpm::ScalarView(vol.data());
    in.points = pm.size();
    in.point_x = mpm::Vec3View(px.data());
    in.point_v = mpm::Vec3View(pv.data());
    in.point_mass = mpm::ScalarView(pm.data());
    return in;
  }
};

template <class T> MPI_Datatype mpi_type();
template <> inline MPI_Datatype mpi_type<double>() { return MPI_DOUBLE; }
template <> inline MPI_Datatype mpi_type<long>() { return MPI_LONG; }

/// Every rank's `local` concatenated on rank 0 in rank order (test-sized data only); empty elsewhere.
template <class T>
std::vector<T> gather_to_root(MPI_Comm comm, const std::vector<T> &local) {
  int rank, size;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int n = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<T> all;
  if (rank == 0) {
    int total = 0;
    for (int q = 0; q < size; ++q) {
      displs[q] = total;
      total += counts[q];
    }
    all.resize(total);
  }
  MPI_Gatherv(local.data(), n, mpi_type<T>(), all.data(), counts.data(), displs.data(), mpi_type<T>(), 0, comm);
  return all;
}

}  // namespace test_fixtures
