#pragma once
// The binary collision of two smooth inelastic spheres of equal mass (m = 1):
//   v_i' = v_i - (1 + alpha)/2 (q.v_ij) q,  v_j' = v_j + (1 + alpha)/2 (q.v_ij) q,
// with q the unit vector from j to i at contact. (The oracle in src/oracle has its own.)
#include <cmath>

#include "engine/pair_prediction.hpp"
#include "rules/contact.hpp"

namespace granshear {

struct CollisionOutcome {
  Vec3 impulse;  // momentum given to i (j receives the opposite)
  Vec3 contact;  // r_i - r_j at contact (minimum image), |contact| = sigma
  double loss;   // kinetic energy lost, (1/4)(1 - alpha^2)(q.v_ij)^2
  double alpha;  // restitution used
};

// Both particles must already be at time `at`. Updates their velocities.
template <class Rule>
inline CollisionOutcome collide(Particle& pi, Particle& pj, double at, const LeesEdwards& le,
                                double inv_L, const Rule& rule, double since_i, double since_j) {
  const PairGeometry g = pair_geometry(pi, pj, at, le, inv_L);
  const double inv_d = 1.0 / std::sqrt(norm2(g.dr));
  const Vec3 q = g.dr * inv_d;
  const double u = dot(q, g.dv);  // < 0 for an approaching pair
  const double alpha = rule.restitution(Contact{std::fabs(u), since_i, since_j});
  const Vec3 dp = q * (-0.5 * (1.0 + alpha) * u);
  pi.v += dp;
  pj.v -= dp;
  ++pi.count;
  ++pj.count;
  return {dp, g.dr, 0.25 * (1.0 - alpha * alpha) * u * u, alpha};
}

}  // namespace granshear
