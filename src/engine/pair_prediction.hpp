#pragma once
// Contact time of two spheres on straight-line flights (the fast engine's; the oracle in
// src/oracle has its own). The prediction is a pure function of the two particle records: it is
// evaluated at the later of the two local times, so it does not depend on when it is called.
// It tests only the minimum image at that time: the caller must make it a time when the pair is
// within L/2 of its colliding image along each axis (in the engine no record is older than its
// sphere's last cell change, so at that time both spheres sit in their present, neighbouring
// cells, and the grid has 4 or more cells per axis).
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/lees_edwards.hpp"
#include "engine/particle.hpp"

namespace granshear {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

// Separation and relative velocity of i and j at time `at` with the Lees-Edwards minimum image.
struct PairGeometry {
  Vec3 dr, dv;
};
inline PairGeometry pair_geometry(const Particle& pi, const Particle& pj, double at,
                                  const LeesEdwards& le, double inv_L) {
  PairGeometry g{pi.position_at(at) - pj.position_at(at), pi.v - pj.v};
  minimum_image(g.dr, g.dv, le, le.strain(at), inv_L);
  return g;
}

// Earliest time >= reference at which |dr + dv t| = sigma while approaching; kNever if none.
// An overlapping pair that approaches collides at once (round-off never lets it pass through),
// and the root uses the cancellation-free form, so the result is never before the reference.
inline double contact_time(const Vec3& dr, const Vec3& dv, double sigma2) {
  const double b = dot(dr, dv);
  if (b >= 0) return kNever;  // receding or tangential: the distance cannot decrease
  const double gap = norm2(dr) - sigma2;
  if (gap <= 0) return 0;
  const double disc = b * b - norm2(dv) * gap;
  if (disc < 0) return kNever;
  return gap / (-b + std::sqrt(disc));
}

// Absolute (local-clock) time of the next collision of i and j on their current flights.
inline double predict_pair(const Particle& pi, const Particle& pj, const LeesEdwards& le,
                           double inv_L, double sigma2) {
  const double ref = std::max(pi.t, pj.t);
  const PairGeometry g = pair_geometry(pi, pj, ref, le, inv_L);
  return ref + contact_time(g.dr, g.dv, sigma2);
}

}  // namespace granshear
