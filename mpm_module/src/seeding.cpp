#include "mpm/seeding.h"

#include <cmath>

#include "mpm/errors.h"

namespace mpm {

SeedResult seed_box(ParticleStore &store, const Decomposition &dec, const double origin[3], double h, int ppc,
                    const double lo[3], const double hi[3], double density, const double velocity[3],
                    const std::function<bool(const double *)> &inside) {
  if (ppc < 1) throw ParameterError("points per cell", ppc, "[1, inf)");
  if (!(density > 0)) throw ParameterError("density", density, "(0, inf)");
  const double ds = h / ppc;
  long n0[3], n1[3];
  // Sub-cell i has its centre at origin + (i + 1/2) ds; keep the centres in [lo, hi). The 1e-9 guards
  // boxes aligned with the lattice against round-off.
  for (int d = 0; d < 3; ++d) {
    n0[d] = static_cast<long>(std::ceil((lo[d] - origin[d]) / ds - 0.5 - 1e-9));
    n1[d] = static_cast<long>(std::ceil((hi[d] - origin[d]) / ds - 0.5 - 1e-9));
  }
  const long ny = n1[1] - n0[1], nz = n1[2] - n0[2];
  const double zero[3] = {0, 0, 0};
  const double *v = velocity ? velocity : zero;
  SeedResult r;
  r.volume_each = ds * ds * ds;
  for (long i = n0[0]; i < n1[0]; ++i)
    for (long j = n0[1]; j < n1[1]; ++j)
      for (long k = n0[2]; k < n1[2]; ++k) {
        const double x[3] = {origin[0] + (i + 0.5) * ds, origin[1] + (j + 0.5) * ds, origin[2] + (k + 0.5) * ds};
        bool mine = true;
        for (int d = 0; d < 3; ++d) mine = mine && x[d] >= dec.sublo[d] && x[d] < dec.subhi[d];
        if (!mine || (inside && !inside(x))) continue;
        const long id = ((i - n0[0]) * ny + (j - n0[1])) * nz + (k - n0[2]);
        store.add(x, v, density * r.volume_each, r.volume_each, 1.0, id);
        ++r.local;
      }
  return r;
}

}  // namespace mpm
