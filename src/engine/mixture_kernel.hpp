#pragma once
// The pair test of the mixture engine, EventEngine<Rule, Mixture> (docs/mixtures.md): the same
// Lees-Edwards minimum image as PairKernel, with a contact distance per pair,
// sigma_ij = (d_i + d_j) / 2, that may grow linearly in time (Lubachevsky-Stillinger growth:
// sigma_ij(t) = s0 (1 + g t) on the engine's local clock). Scalar: the mixture engine does not
// use the smooth engine's two-lane SSE2 passes, which hold one constant sigma^2; without growth
// it uses the smooth kernel's branch-free scalar root with the pair's sigma^2.
#include <cmath>

#include "engine/pair_kernel.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/particle.hpp"

namespace granshear {

// Earliest tau >= 0 at which |dr + dv tau| = s + ds tau, the contact distance s growing at the
// rate ds >= 0, while the gap |dr + dv tau| - (s + ds tau) closes; kNever if never.
// With a = |dv|^2 - ds^2, b = dr.dv - s ds, c = |dr|^2 - s^2 the contact is a root of
// a tau^2 + 2 b tau + c = 0, and b < 0 says the gap closes now.
// - b < 0: the smaller root c / (-b + sqrt(b^2 - a c)) (the cancellation-free form); an
//   overlapping pair (c <= 0) that closes collides at once.
// - b >= 0 (opening): with a >= 0 the gap never closes; with a < 0 (the contact distance grows
//   faster than the pair separates) it closes again at (b + sqrt(b^2 - a c)) / (-a).
// With ds = 0 this is contact_time() operation for operation.
inline double growing_contact_time(const Vec3& dr, const Vec3& dv, double s, double ds) {
  const double b = dot(dr, dv) - s * ds;
  const double a = norm2(dv) - ds * ds;
  const double c = norm2(dr) - s * s;
  if (b < 0) {
    if (c <= 0) return 0;
    const double disc = b * b - a * c;
    if (disc < 0) return kNever;
    return c / (-b + std::sqrt(disc));
  }
  if (a >= 0) return kNever;
  const double disc = b * b - a * c;
  if (disc < 0) return 0;  // overlapping for ever (only from round-off): resolve it now
  return (b + std::sqrt(disc)) / (-a);
}

// Absolute (local-clock) contact time of a and b, contact distance s0 (1 + g t) at local time t.
template <bool S>
[[gnu::always_inline]] inline double mixture_pair_time(const PairKernel<S>& k, const Particle& a,
                                                       const Particle& b, double s0, double g) {
  const double ref = a.t < b.t ? b.t : a.t;
  const double ta = ref - a.t, tb = ref - b.t;
  double dx = (a.r.x + a.v.x * ta) - (b.r.x + b.v.x * tb);
  double dy = (a.r.y + a.v.y * ta) - (b.r.y + b.v.y * tb);
  double dz = (a.r.z + a.v.z * ta) - (b.r.z + b.v.z * tb);
  double dvx = a.v.x - b.v.x;
  k.image(dx, dy, dz, dvx, ref);
  const double dvy = a.v.y - b.v.y, dvz = a.v.z - b.v.z;
  if (g == 0) {
    // Fixed sizes: the identical-sphere kernel's branch-free root with this pair's sigma^2
    // (the same value as growing_contact_time() with ds = 0, operation for operation).
    return PairKernel<S>::contact(dx, dy, dz, dvx, dvy, dvz, ref, s0 * s0);
  }
  const Vec3 dr{dx, dy, dz}, dv{dvx, dvy, dvz};
  return ref + growing_contact_time(dr, dv, s0 * (1.0 + g * ref), s0 * g);
}

}  // namespace granshear
