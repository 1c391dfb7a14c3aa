// Validation (b), its all-continuum arm: why the continuum does not flow out of the silo's orifice.
// The MPM library alone, no grains and no LIGGGHTS: a block of the continuum (the silo deck's material:
// E 5 MPa, nu 0.3, 1500 kg/m^3, friction angle given) in a square tube with frictionless sides, standing
// on the silo's orifice plate (an STL of input_scripts/silo/make_silo_meshes.py), under gravity. Prints
// the mass more than 5 mm below the plate and the lowest point every 0.02 s. Run on purpose, not in CI.
//
//   python3 input_scripts/silo/make_silo_meshes.py --diameter 0.054 --orifice 0.018 --outdir /tmp/plate
//   build/bin/continuum_orifice CELL FRICTION_DEG HALF_WIDTH PLATE_STL [SECONDS] [FREE_BEHIND_CELLS] [OPTIONS]
// (tools/build builds it).
//
// HALF_WIDTH: the tube's and the block's half width [m] (0.018: the block covers the plate's middle; less
// than the orifice's radius: a column inside the hole, nothing under it); PLATE_STL "none": no plate
// (free fall). FREE_BEHIND_CELLS k (0 = off): nodes more than k cells behind the plate are left free (the
// plate as a thin sheet, not a solid below it).
// OPTIONS, each NAME=VALUE:
//   transfer=apic|picflip  flip=F (picflip's FLIP fraction, default 0.95)  advect=points|grid (picflip)
//   wall=nodes|points  the plate holds grid nodes (as the plugin's walls), or pushes each point that comes
//                      within a quarter cell of it with a damped penalty force (stiffness E h / 2 per point,
//                      half-critical damping) and holds no node
//   youngs=E [Pa]      dt_factor=K (the step is K times half the stable step)
#include <mpm/boundary.h>
#include <mpm/decomposition.h>
#include <mpm/kernels.h>
#include <mpm/particles.h>
#include <mpm/seeding.h>
#include <mpm/solver.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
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

// The plate as a penalty contact on the points: each point within `reach` of the plate gets a force
// along the plate's normal, k times its penetration less a half-critical damping of its normal speed
// (never pulling), spread to its nodes as an external force before the grid update.
void push_points_off(mpm::Solver &solver, const mpm::WallGeometry &plate, const mpm::ParticleViews &p, double reach,
                     double stiffness) {
  const mpm::SolverParams &sp = solver.params();
  for (std::size_t n = 0; n < p.count; ++n) {
    Eigen::Vector3d normal;
    const double gap = plate.distance(Eigen::Vector3d(p.x[n][0], p.x[n][1], p.x[n][2]), normal);
    const double penetration = reach - gap;
    if (penetration <= 0) continue;
    const double vn = normal.dot(Eigen::Vector3d(p.v[n][0], p.v[n][1], p.v[n][2]));
    const double damping = std::sqrt(stiffness * *p.mass[n]);  // 2 x 0.5 x sqrt(k m)
    const double fn = std::max(0.0, stiffness * penetration - damping * vn);
    const mpm::Stencil3<mpm::QuadraticBSpline> st(p.x[n], sp.origin, sp.h);
    for (int q = 0; q < st.size; ++q) {
      const int a = q / 9, b = (q / 3) % 3, c = q % 3;
      mpm::GridNode &node = solver.grid().touch(st.base[0] + a, st.base[1] + b, st.base[2] + c);
      for (int d = 0; d < 3; ++d) node.force[d] += st.weight[q] * fn * normal[d];
    }
  }
}

}  // namespace

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  auto usage = [&] {
    std::fprintf(stderr,
                 "usage: %s CELL FRICTION_DEG HALF_WIDTH PLATE_STL|none [SECONDS] [FREE_BEHIND_CELLS] [NAME=VALUE ...]\n"
                 "  transfer=apic|picflip flip=F advect=points|grid wall=nodes|points youngs=E dt_factor=K\n",
                 argv[0]);
    MPI_Finalize();
    return 2;
  };
  if (argc < 5) return usage();
  const double h = std::atof(argv[1]), friction_deg = std::atof(argv[2]), half = std::atof(argv[3]);
  int positional = 5;
  while (positional < argc && std::strchr(argv[positional], '=') == nullptr) ++positional;
  const double seconds = positional > 5 ? std::atof(argv[5]) : 0.1;
  const double free_behind_cells = positional > 6 ? std::atof(argv[6]) : 0.0;
  std::map<std::string, std::string> opt = {{"transfer", "apic"}, {"flip", "0.95"}, {"advect", "points"},
                                            {"wall", "nodes"},    {"youngs", "5e6"}, {"dt_factor", "1"}};
  for (int i = positional; i < argc; ++i) {
    const char *eq = std::strchr(argv[i], '=');
    const std::string name(argv[i], eq ? eq - argv[i] : std::strlen(argv[i]));
    if (!eq || !opt.count(name)) {
      std::fprintf(stderr, "unknown option '%s'\n", argv[i]);
      return usage();
    }
    opt[name] = eq + 1;
  }
  const bool point_wall = opt["wall"] == "points";
  if ((opt["wall"] != "nodes" && !point_wall) || (opt["transfer"] != "apic" && opt["transfer"] != "picflip") ||
      (opt["advect"] != "points" && opt["advect"] != "grid")) {
    std::fprintf(stderr, "bad option value\n");
    return usage();
  }
  const double lo[3] = {-0.03, -0.03, -0.3}, hi[3] = {0.03, 0.03, 0.08};  // room below for 0.1 s of a jet
  const bool periodic[3] = {false, false, false};
  const auto dec = mpm::make_brick_decomposition(MPI_COMM_SELF, lo, hi, periodic);
  mpm::DruckerPragerParams mat;
  mat.youngs = std::atof(opt["youngs"].c_str());
  mat.poisson = 0.3;
  mat.density = 1500;
  mat.friction_angle_deg = friction_deg;
  mpm::SolverParams sp;
  sp.h = h;
  sp.gravity[2] = -9.81;
  if (opt["transfer"] == "picflip") {
    sp.transfer = mpm::TransferScheme::PicFlip;
    sp.flip_fraction = std::atof(opt["flip"].c_str());
    sp.advect_with_grid_velocity = opt["advect"] == "grid";
  }
  mpm::Solver solver(sp, mat, dec);
  std::shared_ptr<const mpm::WallGeometry> plate;
  if (std::strcmp(argv[4], "none") != 0) {
    plate = std::make_shared<mpm::TriangleSoupDistance>(read_ascii_stl(argv[4]), 0.5 * h, 3.0 * h);  // as the plugin
    if (free_behind_cells > 0) plate = std::make_shared<SheetBehind>(plate, free_behind_cells * h);
    if (!point_wall) {
      mpm::Wall wall;
      wall.geometry = plate;
      wall.contact = mpm::WallContact::Slip;
      solver.add_wall(wall);
    }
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
  const double dt = 0.5 * std::atof(opt["dt_factor"].c_str()) * solver.stable_time_step(p);
  std::printf("cell %g m, friction %g deg, half width %g m, %zu points, dt %.3g s; transfer %s flip %s advect %s, "
              "wall on %s, E %s Pa\n",
              h, friction_deg, half, p.count, dt, opt["transfer"].c_str(), opt["flip"].c_str(), opt["advect"].c_str(),
              opt["wall"].c_str(), opt["youngs"].c_str());
  int next_report = 0;
  for (double t = 0; t < seconds;) {
    if (point_wall && plate) {
      solver.particles_to_grid(p);
      solver.reverse_exchange();
      push_points_off(solver, *plate, p, 0.25 * h, 0.5 * mat.youngs * h);  // the points' half spacing at 2 per cell
      solver.grid_update(dt);
      solver.set_time(solver.time() + dt);
      solver.apply_boundary_conditions();  // the tube's sides
      solver.forward_exchange();
      solver.grid_to_particles(p, dt);
      solver.return_mapping(p);
      solver.advect(p, dt);
    } else {
      solver.step(p, dt);
    }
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
