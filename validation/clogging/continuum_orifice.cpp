// Validation (b), its all-continuum arm: why the continuum does not flow out of the silo's orifice.
// The MPM library alone, no grains and no LIGGGHTS: a block of the continuum (the silo deck's material:
// E 5 MPa, nu 0.3, 1500 kg/m^3, friction angle given) in a square tube with frictionless sides, standing
// on the silo's orifice plate (an STL of input_scripts/silo/make_silo_meshes.py), under gravity. Prints
// the mass more than 5 mm below the plate and the lowest point every 0.02 s. Run on purpose, not in CI.
//
//   python3 input_scripts/silo/make_silo_meshes.py --diameter 0.054 --orifice 0.018 --outdir /tmp/plate
//   build/bin/continuum_orifice CELL FRICTION_DEG HALF_WIDTH PLATE_STL [SECONDS] [FREE_BEHIND_CELLS]
// (tools/build builds it).
//
// HALF_WIDTH: the tube's and the block's half width [m] (0.018: the block covers the plate's middle; less
// than the orifice's radius: a column inside the hole, nothing under it); PLATE_STL "none": no plate
// (free fall). FREE_BEHIND_CELLS k: nodes more than k cells behind the plate are left free (the plate as
// a thin sheet, not a solid below it).
#include <mpm/boundary.h>
#include <mpm/decomposition.h>
#include <mpm/particles.h>
#include <mpm/seeding.h>
#include <mpm/solver.h>
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

std::vector<double> read_ascii_stl(const char *path) {
  std::vector<double> triangles;
  std::ifstream in(path);
  std::string word;
  while (in >> word)
    if (word == "vertex")
      for (int d = 0; d < 3; ++d) {
        double c;
        in >> c;
        triangles.push_back(c);
      }
  return triangles;
}

// The plate's signed distance with everything deeper than `depth` behind it counted as free space.
class SheetBehind : public mpm::WallGeometry {
 public:
  SheetBehind(std::shared_ptr<const mpm::WallGeometry> surface, double depth) : surface_(std::move(surface)), depth_(depth) {}
  double distance(const Eigen::Vector3d &x, Eigen::Vector3d &normal) const override {
    const double d = surface_->distance(x, normal);
    return d < -depth_ ? 1.0 : d;
  }

 private:
  std::shared_ptr<const mpm::WallGeometry> surface_;
  double depth_;
};

}  // namespace

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s CELL FRICTION_DEG HALF_WIDTH PLATE_STL|none [SECONDS] [FREE_BEHIND_CELLS]\n", argv[0]);
    MPI_Finalize();
    return 2;
  }
  const double h = std::atof(argv[1]), friction_deg = std::atof(argv[2]), half = std::atof(argv[3]);
  const double seconds = argc > 5 ? std::atof(argv[5]) : 0.1;
  const double lo[3] = {-0.03, -0.03, -0.08}, hi[3] = {0.03, 0.03, 0.08};
  const bool periodic[3] = {false, false, false};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, periodic);
  mpm::DruckerPragerParams mat;
  mat.youngs = 5e6;
  mat.poisson = 0.3;
  mat.density = 1500;
  mat.friction_angle_deg = friction_deg;
  mpm::SolverParams sp;
  sp.h = h;
  sp.gravity[2] = -9.81;
  mpm::Solver solver(sp, mat, dec);
  if (std::strcmp(argv[4], "none") != 0) {
    std::shared_ptr<const mpm::WallGeometry> plate =
        std::make_shared<mpm::TriangleSoupDistance>(read_ascii_stl(argv[4]), 0.5 * h, 3.0 * h);  // as the plugin
    if (argc > 6) plate = std::make_shared<SheetBehind>(plate, std::atof(argv[6]) * h);
    mpm::Wall wall;
    wall.geometry = plate;
    wall.contact = mpm::WallContact::Slip;
    solver.add_wall(wall);
  }
  const double side = half;  // the tube's frictionless sides
  for (int d = 0; d < 2; ++d)
    for (int s = -1; s <= 1; s += 2) {
      Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
      point[d] = s * side;
      normal[d] = -s;
      mpm::Wall wall;
      wall.geometry = std::make_shared<mpm::HalfSpace>(point, normal);
      wall.contact = mpm::WallContact::Slip;
      solver.add_wall(wall);
    }
  mpm::ParticleStore store;
  const double block_lo[3] = {-half, -half, 0.0}, block_hi[3] = {half, half, 0.06};
  mpm::seed_box(store, dec, sp.origin, sp.h, 2, block_lo, block_hi, mat.density);
  auto p = store.views();
  double total = 0;
  for (std::size_t i = 0; i < p.count; ++i) total += *p.mass[i];
  const double dt = 0.5 * solver.stable_time_step(p);
  std::printf("cell %g m, friction %g deg, half width %g m, %zu points, dt %.3g s\n", h, friction_deg, half, p.count, dt);
  int next_report = 0;
  for (double t = 0; t < seconds;) {
    solver.step(p, dt);
    t += dt;
    if (t >= next_report * 0.02) {
      double below = 0, zmin = 1e30;
      for (std::size_t i = 0; i < p.count; ++i) {
        if (p.x[i][2] < -0.005) below += *p.mass[i];
        zmin = std::min(zmin, p.x[i][2]);
      }
      std::printf("t %.3f s: %.4f of %.4f kg more than 5 mm below the plate, lowest point %+.2f mm\n", t, below,
                  total, 1e3 * zmin);
      std::fflush(stdout);
      ++next_report;
    }
  }
  MPI_Finalize();
  return 0;
}
