/// Placing new grains among existing ones: the enrichment's sampling of grains to the local density.
///
/// Random darts alone jam: random sequential adsorption of spheres stops near a packing fraction of 0.38,
/// far below a dense bed's 0.55-0.6, so a cell of continuum turned into grains by darts keeps about a third
/// of its mass in the continuum. Here a grain that no dart places directly starts from its best darts (the
/// least overlap) and is moved out of the spheres it overlaps, the others held fixed, until no overlap
/// exceeds the allowed one: a newcomer slides into the hole next to where it landed, as grains poured
/// into a bed do.
#pragma once

#include <array>
#include <functional>
#include <unordered_map>
#include <vector>

namespace mpm {

struct PackingParams {
  int attempts = 30;         ///< random darts per grain
  int relaxed_starts = 30;   ///< of those darts, how many of the least overlapping are relaxed when none fits
  int relax_iterations = 100; ///< moves per relaxed start
  /// Throws ParameterError naming the first parameter out of range.
  void validate() const;
};

class SpherePacker {
 public:
  /// `bin`: hash cell edge, at least the largest diameter that will be added.
  explicit SpherePacker(double bin);

  /// A sphere that new ones must not overlap (by more than the allowed overlap).
  void add(const double x[3], double r);

  /// Places a sphere of radius r with its centre in the box [lo, hi): overlapping no sphere by more than
  /// `allowed` (a length) and accepted by `admissible(x, r)` (walls; empty = everywhere). Darts come from
  /// `uniform()` in [0, 1). On success x holds the centre, the sphere is added, and true is returned.
  bool place(double r, const double lo[3], const double hi[3], double allowed, const PackingParams &params,
             const std::function<double()> &uniform, const std::function<bool(const double *, double)> &admissible,
             double x[3]);

  /// Largest overlap of a sphere of radius r at x with any added sphere (0 when it touches none).
  double max_overlap(const double x[3], double r) const;

 private:
  struct Key {
    long i, j, k;
    bool operator==(const Key &o) const { return i == o.i && j == o.j && k == o.k; }
  };
  struct KeyHash {
    std::size_t operator()(const Key &c) const;
  };
  Key key(const double *x) const;
  /// Calls f(sphere) for the added spheres within reach of a sphere of radius r at x (bins only) until f
  /// returns true; returns whether one did.
  template <class F>
  bool for_each_near(const double x[3], double r, F f) const;
  /// Whether a sphere of radius r at x overlaps no added sphere by more than `allowed` (stops at the first).
  bool fits(const double x[3], double r, double allowed) const;
  /// Moves x out of the spheres it overlaps (each by its overlap along the line of centres, the pushes
  /// summed), clamped to the box, until the overlap is within `allowed`; true when it got there.
  bool relax(double x[3], double r, const double lo[3], const double hi[3], double allowed, int iterations) const;

  double bin_;
  double rmax_ = 0.0;
  std::unordered_map<Key, std::vector<std::array<double, 4>>, KeyHash> map_;
};

}  // namespace mpm
