#include "mpm/packing.h"

#include <algorithm>
#include <cmath>

#include "mpm/errors.h"

namespace mpm {

void PackingParams::validate() const {
  if (attempts < 1) throw ParameterError("attempts", attempts, "[1, inf)");
  if (relaxed_starts < 0 || relaxed_starts > attempts) throw ParameterError("relaxed_starts", relaxed_starts, "[0, attempts]");
  if (relax_iterations < 1) throw ParameterError("relax_iterations", relax_iterations, "[1, inf)");
}

std::size_t SpherePacker::KeyHash::operator()(const Key &c) const {
  return static_cast<std::size_t>(c.i * 73856093L ^ c.j * 19349663L ^ c.k * 83492791L);
}

SpherePacker::SpherePacker(double bin) : bin_(bin) {
  if (!(bin > 0.0) || !std::isfinite(bin)) throw ParameterError("packing bin", bin, "(0, inf)");
}

SpherePacker::Key SpherePacker::key(const double *x) const {
  return Key{static_cast<long>(std::floor(x[0] / bin_)), static_cast<long>(std::floor(x[1] / bin_)),
             static_cast<long>(std::floor(x[2] / bin_))};
}

void SpherePacker::add(const double x[3], double r) {
  map_[key(x)].push_back({x[0], x[1], x[2], r});
  rmax_ = std::max(rmax_, r);
}

template <class F>
bool SpherePacker::for_each_near(const double x[3], double r, F f) const {
  const Key c = key(x);
  const long span = static_cast<long>(std::ceil((r + rmax_) / bin_));
  for (long i = c.i - span; i <= c.i + span; ++i)
    for (long j = c.j - span; j <= c.j + span; ++j)
      for (long k = c.k - span; k <= c.k + span; ++k) {
        auto it = map_.find(Key{i, j, k});
        if (it == map_.end()) continue;
        for (const auto &g : it->second)
          if (f(g)) return true;
      }
  return false;
}

bool SpherePacker::fits(const double x[3], double r, double allowed) const {
  return !for_each_near(x, r, [&](const std::array<double, 4> &g) {
    const double dx = g[0] - x[0], dy = g[1] - x[1], dz = g[2] - x[2];
    const double reach = g[3] + r;
    const double d2 = dx * dx + dy * dy + dz * dz;
    return d2 < reach * reach && reach - std::sqrt(d2) > allowed;
  });
}

double SpherePacker::max_overlap(const double x[3], double r) const {
  double worst = 0.0;
  for_each_near(x, r, [&](const std::array<double, 4> &g) {
    const double dx = g[0] - x[0], dy = g[1] - x[1], dz = g[2] - x[2];
    const double reach = g[3] + r;
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < reach * reach) worst = std::max(worst, reach - std::sqrt(d2));
    return false;
  });
  return worst;
}

bool SpherePacker::relax(double x[3], double r, const double lo[3], const double hi[3], double allowed,
                         int iterations) const {
  for (int it = 0; it < iterations; ++it) {
    double push[3] = {0, 0, 0}, worst = 0.0;
    for_each_near(x, r, [&](const std::array<double, 4> &g) {
      const double d[3] = {x[0] - g[0], x[1] - g[1], x[2] - g[2]};
      const double reach = g[3] + r;
      const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      if (d2 >= reach * reach) return false;
      const double dist = std::sqrt(d2), overlap = reach - dist;
      worst = std::max(worst, overlap);
      if (dist < 1e-12 * reach) {
        push[0] += overlap;  // concentric: any direction out
        return false;
      }
      for (int e = 0; e < 3; ++e) push[e] += overlap * d[e] / dist;
      return false;
    });
    if (worst <= allowed) return true;
    for (int e = 0; e < 3; ++e) {
      // the centre stays in the box: half-open at hi
      const double top = std::nextafter(hi[e], lo[e]);
      x[e] = std::min(std::max(x[e] + push[e], lo[e]), top);
    }
  }
  return max_overlap(x, r) <= allowed;
}

bool SpherePacker::place(double r, const double lo[3], const double hi[3], double allowed, const PackingParams &params,
                         const std::function<double()> &uniform,
                         const std::function<bool(const double *, double)> &admissible, double x[3]) {
  for (int e = 0; e < 3; ++e)
    if (!(hi[e] > lo[e])) return false;
  struct Dart {
    double overlap;
    std::array<double, 3> x;
  };
  // Darts alone (no relaxed starts) are tested with an early exit and not kept: the conversions' usual path.
  const bool keep_missed = params.relaxed_starts > 0;
  std::vector<Dart> missed;
  if (keep_missed) missed.reserve(params.attempts);
  for (int attempt = 0; attempt < params.attempts; ++attempt) {
    std::array<double, 3> p;
    for (int e = 0; e < 3; ++e) p[e] = lo[e] + uniform() * (hi[e] - lo[e]);
    if (admissible && !admissible(p.data(), r)) continue;
    if (fits(p.data(), r, allowed)) {
      for (int e = 0; e < 3; ++e) x[e] = p[e];
      add(x, r);
      return true;
    }
    if (keep_missed) missed.push_back({max_overlap(p.data(), r), p});
  }
  std::sort(missed.begin(), missed.end(), [](const Dart &a, const Dart &b) { return a.overlap < b.overlap; });
  const int starts = std::min<int>(params.relaxed_starts, static_cast<int>(missed.size()));
  for (int s = 0; s < starts; ++s) {
    double p[3] = {missed[s].x[0], missed[s].x[1], missed[s].x[2]};
    if (!relax(p, r, lo, hi, allowed, params.relax_iterations)) continue;
    if (admissible && !admissible(p, r)) continue;
    for (int e = 0; e < 3; ++e) x[e] = p[e];
    add(x, r);
    return true;
  }
  return false;
}

}  // namespace mpm
