#pragma once
// When an engine rebuilds (all spheres to one time, time origin moved there, grid and predictions
// rebuilt): at every strain wrap under shear, and every `every` collisions in any case, so local
// times stay small in runs of 1e9+ collisions. The oracle (src/oracle) does not rebuild: it
// keeps absolute time and an unbounded offset.
#include <cmath>
#include <cstdint>

#include "core/lees_edwards.hpp"
#include "engine/pair_prediction.hpp"

namespace granshear {

// The strain only matters mod 1 (the offset only mod L); engines keep it in [-1/2, 1/2].
inline double reduced_strain(double g) {
  return g - std::nearbyint(g);
}

struct RebuildSchedule {
  double wrap_time = kNever;                   // local time at which |strain| reaches 1/2
  std::uint64_t rebase_at_collisions = ~0ull;  // collision count of the next plain rebase

  static std::uint64_t default_interval(std::size_t n) { return 100ull * n; }

  static RebuildSchedule make(const LeesEdwards& le, std::uint64_t collisions, std::size_t n,
                              std::uint64_t every) {
    RebuildSchedule s;
    s.wrap_time = le.wrap_time();
    s.rebase_at_collisions = collisions + (every > 0 ? every : default_interval(n));
    return s;
  }

  // Strain after a rebuild at local time t: reduced by one when the rebuild is the wrap.
  static double strain_after(const LeesEdwards& le, double t, bool wrap) {
    const double g = le.strain(t);
    if (!wrap) return g;
    return le.shear_rate > 0 ? g - 1.0 : g + 1.0;
  }
};

}  // namespace granshear
