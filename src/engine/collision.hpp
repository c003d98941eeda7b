#pragma once
// The binary collision of two smooth inelastic spheres of equal mass (m = 1):
//   v_i' = v_i - (1 + alpha)/2 (q.v_ij) q,  v_j' = v_j + (1 + alpha)/2 (q.v_ij) q,
// with q the unit vector from j to i at contact; and of two rough spheres (collide_rough, below).
// (The oracle in src/oracle has its own.)
#include <cmath>

#include "engine/pair_prediction.hpp"
#include "rules/contact.hpp"
#include "rules/grain_model.hpp"

namespace granshear {

struct CollisionOutcome {
  Vec3 impulse;  // momentum given to i (j receives the opposite)
  Vec3 contact;  // r_i - r_j at contact (minimum image), |contact| = sigma
  double loss;   // kinetic energy lost, (1/4)(1 - alpha^2)(q.v_ij)^2 (+ the tangential part)
  double alpha;  // restitution used
};

// The normal part of a contact, shared by both collision rules: the geometry at `at`, the unit
// vector q from j to i, u = q.v_ij (< 0 for an approaching pair), the rule's restitution and the
// normal impulse on i, -(1 + alpha)/2 u q.
struct NormalContact {
  PairGeometry g;
  Vec3 q;
  double u;
  double alpha;
  Vec3 dp;
};

template <class Rule>
inline NormalContact normal_contact(const Particle& pi, const Particle& pj, double at,
                                    const LeesEdwards& le, double inv_L, const Rule& rule,
                                    double since_i, double since_j) {
  const PairGeometry g = pair_geometry(pi, pj, at, le, inv_L);
  const double inv_d = 1.0 / std::sqrt(norm2(g.dr));
  const Vec3 q = g.dr * inv_d;
  const double u = dot(q, g.dv);
  const double alpha = rule.restitution(Contact{std::fabs(u), since_i, since_j});
  return {g, q, u, alpha, q * (-0.5 * (1.0 + alpha) * u)};
}

// Both particles must already be at time `at`. Updates their velocities.
template <class Rule>
inline CollisionOutcome collide(Particle& pi, Particle& pj, double at, const LeesEdwards& le,
                                double inv_L, const Rule& rule, double since_i, double since_j) {
  const NormalContact c = normal_contact(pi, pj, at, le, inv_L, rule, since_i, since_j);
  pi.v += c.dp;
  pj.v -= c.dp;
  ++pi.count;
  ++pj.count;
  return {c.dp, c.g.dr, 0.25 * (1.0 - c.alpha * c.alpha) * c.u * c.u, c.alpha};
}

// Rough spheres (docs/rough-spheres.md section 1; Lun, J. Fluid Mech. 233, 539 (1991);
// Huthmann & Zippelius, Phys. Rev. E 56, R6275 (1997)). Mass m = 1, diameter sigma, moment of
// inertia I = q_I sigma^2 / 4, angular velocities w_i, w_j. With n the unit vector from j to i,
// the surfaces at the contact point move relative to each other with
//   g = v_ij + (sigma/2) n x (w_i + w_j),   g_n = (n.g) n = (n.v_ij) n,   g_t = g - g_n.
// The impulse J on i (-J on j) that gives n.g' = -alpha n.g and g_t' = -beta g_t is
//   J = -(1 + alpha)/2 g_n - eta g_t,   eta = q_I (1 + beta) / (2 (1 + q_I)),
//   v_i' = v_i + J,  v_j' = v_j - J,  w_i' = w_i - (2 / (q_I sigma)) n x J = w_j' - w_j + w_i,
// and the kinetic energy (translational + rotational) falls by
//   (1/4)(1 - alpha^2) |g_n|^2 + (1/4) q_I/(1 + q_I) (1 - beta^2) |g_t|^2.
// The normal part is collide()'s own (normal_contact) and the tangential part is added to it,
// so beta = -1 (eta = 0) gives the smooth collision bit for bit (and leaves w unchanged).
template <class Rule>
inline CollisionOutcome collide_rough(Particle& pi, Particle& pj, Vec3& wi, Vec3& wj, double at,
                                      const LeesEdwards& le, double inv_L, const Rule& rule,
                                      const RoughSpheres& m, double sigma, double since_i,
                                      double since_j) {
  const NormalContact c = normal_contact(pi, pj, at, le, inv_L, rule, since_i, since_j);
  const PairGeometry& g = c.g;
  const Vec3& q = c.q;
  const double u = c.u;
  const double alpha = c.alpha;
  const Vec3& dp_n = c.dp;
  // Tangential relative velocity of the contact point: v_ij minus its normal part, plus the
  // surface velocities (sigma/2) q x (w_i + w_j).
  const Vec3 gt = g.dv - q * u + cross(q, wi + wj) * (0.5 * sigma);
  const double eta = m.inertia_q * (1.0 + m.beta) / (2.0 * (1.0 + m.inertia_q));
  const Vec3 dp_t = gt * (-eta);
  const Vec3 dp = dp_n + dp_t;
  pi.v += dp;
  pj.v -= dp;
  const Vec3 dw = cross(q, dp_t) * (-2.0 / (m.inertia_q * sigma));
  wi += dw;
  wj += dw;
  ++pi.count;
  ++pj.count;
  const double loss =
      0.25 * (1.0 - alpha * alpha) * u * u +
      0.25 * m.inertia_q / (1.0 + m.inertia_q) * (1.0 - m.beta * m.beta) * norm2(gt);
  return {dp, g.dr, loss, alpha};
}

// Mixtures (docs/mixtures.md): spheres of masses m_i, m_j touching at the contact distance
// sigma_ij (q = r_ij / sigma_ij), which may grow at the rate ds (Lubachevsky-Stillinger growth;
// 0 otherwise). With u = q.v_ij and w = u - ds the rate at which the gap closes (< 0), the normal
// impulse on i, J = -(1 + alpha) mu w q with the reduced mass mu = m_i m_j / (m_i + m_j), gives
// w' = -alpha w and conserves momentum:
//   v_i' = v_i + J / m_i,  v_j' = v_j - J / m_j.
// Without growth the kinetic energy falls by (1/2) mu (1 - alpha^2) u^2 (the loss reported is
// (1/2) mu (u^2 - u'^2) in general: growth collisions can add energy).
template <class Rule>
inline CollisionOutcome collide_mixture(Particle& pi, Particle& pj, double mi, double mj, double ds,
                                        double at, const LeesEdwards& le, double inv_L,
                                        const Rule& rule, double since_i, double since_j) {
  const PairGeometry g = pair_geometry(pi, pj, at, le, inv_L);
  const double inv_d = 1.0 / std::sqrt(norm2(g.dr));
  const Vec3 q = g.dr * inv_d;
  const double u = dot(q, g.dv);
  const double w = u - ds;
  const double alpha = rule.restitution(Contact{std::fabs(w), since_i, since_j});
  const double mu = mi * mj / (mi + mj);
  const double du = -(1.0 + alpha) * w;  // change of u
  const Vec3 J = q * (mu * du);
  pi.v += J * (1.0 / mi);
  pj.v -= J * (1.0 / mj);
  ++pi.count;
  ++pj.count;
  const double u2 = u + du;
  return {J, g.dr, 0.5 * mu * (u * u - u2 * u2), alpha};
}

}  // namespace granshear
