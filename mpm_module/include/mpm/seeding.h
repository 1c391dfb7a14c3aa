/// Seeding material points: a regular lattice of ppc^3 points per grid cell inside a region.
#pragma once

#include <functional>

#include "mpm/decomposition.h"
#include "mpm/particles.h"

namespace mpm {

struct SeedResult {
  std::size_t local = 0;   ///< points added on this rank
  double volume_each = 0;  ///< reference volume of each point (h/ppc)^3
};

/// Adds points at the centres of the ppc^3 sub-cells of the grid whose centres lie in the box [lo, hi)
/// and in this rank's subdomain, and for which `inside` (when given) is true. Mass = density x volume.
/// Identifiers are the lattice index, so they agree on any number of ranks.
SeedResult seed_box(ParticleStore &store, const Decomposition &dec, const double origin[3], double h, int ppc,
                    const double lo[3], const double hi[3], double density, const double velocity[3] = nullptr,
                    const std::function<bool(const double *)> &inside = {});

}  // namespace mpm
