// Times the MPM step on a 3D Drucker-Prager column (quadratic B-spline, APIC, SVD return mapping).
// Prints one line `MPM_BENCH key value ...` on rank 0; benchmarks/mpm_throughput runs it on np 1 and 2.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "mpm/migration.h"
#include "mpm/seeding.h"
#include "mpm/solver.h"

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const double h = argc > 1 ? std::atof(argv[1]) : 0.01;     // grid spacing
  const int steps = argc > 2 ? std::atoi(argv[2]) : 100;     // timed steps
  const int warmup = argc > 3 ? std::atoi(argv[3]) : 20;
  const double side = 0.3;  // column 0.3 x 0.3 x 0.3 m; 2x2x2 points per cell: 216k points at h = 0.01

  const double lo[3] = {0, 0, 0}, hi[3] = {0.8, 0.8, 0.4};
  const bool per[3] = {false, false, false};
  const int procgrid[3] = {size, 1, 1};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_WORLD, lo, hi, per, procgrid);
  mpm::DruckerPragerParams mat;
  mat.youngs = 1e6;
  mat.poisson = 0.3;
  mat.density = 1500;
  mat.friction_angle_deg = 30;
  mpm::SolverParams sp;
  sp.h = h;
  sp.gravity[2] = -9.81;
  sp.migration_margin = 0.0;
  mpm::Solver solver(sp, mat, dec);
  mpm::Wall floor;
  floor.geometry = std::make_shared<mpm::HalfSpace>(Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, 1));
  floor.contact = mpm::WallContact::Coulomb;
  floor.friction = 0.5;
  solver.add_wall(floor);
  mpm::ParticleStore store;
  const double clo[3] = {0.4 - side / 2, 0.4 - side / 2, 0.02}, chi[3] = {0.4 + side / 2, 0.4 + side / 2, 0.02 + side};
  mpm::seed_box(store, dec, sp.origin, h, 2, clo, chi, mat.density);
  const double dt = 0.5 * solver.stable_time_step(store.views());

  double t_stage[8] = {0};
  const char *names[8] = {"p2g", "reverse", "grid", "bc", "forward", "g2p", "return", "advect+migrate"};
  unsigned long long point_steps = 0;
  double t_total = 0;
  for (int s = 0; s < warmup + steps; ++s) {
    auto p = store.views();
    const bool timed = s >= warmup;
    double t0 = MPI_Wtime(), t;
    double *acc = t_stage;
    auto lap = [&](int k) {
      t = MPI_Wtime();
      if (timed) acc[k] += t - t0;
      t0 = t;
    };
    const double start = t0;
    solver.particles_to_grid(p);
    lap(0);
    solver.reverse_exchange();
    lap(1);
    solver.grid_update(dt);
    lap(2);
    solver.apply_boundary_conditions();
    lap(3);
    solver.forward_exchange();
    lap(4);
    solver.grid_to_particles(p, dt);
    lap(5);
    solver.return_mapping(p);
    lap(6);
    solver.advect(p, dt);
    mpm::migrate_points(store, dec);
    lap(7);
    if (timed) {
      t_total += t - start;
      point_steps += store.size();
    }
  }
  unsigned long long total_ps = 0, npoints = store.size(), total_points = 0;
  MPI_Reduce(&point_steps, &total_ps, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&npoints, &total_points, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  double t_max = 0, stages_max[8];
  MPI_Reduce(&t_total, &t_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Reduce(t_stage, stages_max, 8, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  unsigned long long grid_bytes = solver.grid().allocated_bytes(), total_grid = 0;
  MPI_Reduce(&grid_bytes, &total_grid, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  if (rank == 0) {
    const double per_core = total_ps / t_max / size;
    std::printf("MPM_BENCH np %d points %llu steps %d seconds %.4f particle_steps_per_s_per_core %.4e "
                "point_bytes %d grid_bytes_per_point %.1f\n",
                size, total_points, steps, t_max, per_core, mpm::ParticleStore::kRecord * 8,
                double(total_grid) / double(total_points));
    std::printf("MPM_STAGES");
    for (int k = 0; k < 8; ++k) std::printf(" %s %.1f%%", names[k], 100.0 * stages_max[k] / t_max);
    std::printf("\n");
  }
  MPI_Finalize();
  return 0;
}
