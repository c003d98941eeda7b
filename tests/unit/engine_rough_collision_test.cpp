// The rough-sphere collision (engine/collision.hpp, collide_rough; docs/rough-spheres.md) on
// single contacts: the contact-point relative velocity obeys n.g' = -alpha n.g and
// g_t' = -beta g_t; momentum and angular momentum (orbital about the origin + spin) are
// conserved; the energy falls by exactly the reported loss (zero for alpha = 1, beta = +-1);
// beta = -1 is the smooth collision bit for bit and leaves the spins alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/collision.hpp"
#include "rules/constant_alpha.hpp"

namespace granshear {
namespace {

struct Contact2 {
  Particle pi, pj;
  Vec3 wi, wj;
};

// Two spheres touching (|r_i - r_j| = sigma) in a large unsheared box, approaching.
Contact2 random_contact(std::mt19937_64& g, double sigma) {
  std::normal_distribution<double> N(0.0, 1.0);
  Contact2 c;
  for (;;) {
    Vec3 n{N(g), N(g), N(g)};
    n *= 1.0 / norm(n);
    c.pi.r = Vec3{N(g), N(g), N(g)};
    c.pj.r = c.pi.r - n * sigma;
    c.pi.v = {N(g), N(g), N(g)};
    c.pj.v = {N(g), N(g), N(g)};
    c.wi = {N(g), N(g), N(g)};
    c.wj = {N(g), N(g), N(g)};
    if (dot(n, c.pi.v - c.pj.v) < 0) return c;
  }
}

Vec3 contact_velocity(const Contact2& c, double sigma) {
  const Vec3 dr = c.pi.r - c.pj.r;
  const Vec3 n = dr * (1.0 / norm(dr));
  return c.pi.v - c.pj.v + cross(n, c.wi + c.wj) * (0.5 * sigma);
}

double energy(const Contact2& c, double inertia) {
  return 0.5 * (norm2(c.pi.v) + norm2(c.pj.v)) + 0.5 * inertia * (norm2(c.wi) + norm2(c.wj));
}

Vec3 angular_momentum(const Contact2& c, double inertia) {
  return cross(c.pi.r, c.pi.v) + cross(c.pj.r, c.pj.v) + (c.wi + c.wj) * inertia;
}

const LeesEdwards kBigBox{1000.0, 0.0, 0.0};

TEST(RoughCollision, ContactVelocityRuleConservationAndLoss) {
  std::mt19937_64 g(7);
  for (const double sigma : {1.0, 0.7}) {
    for (const double alpha : {1.0, 0.8, 0.3}) {
      for (const double beta : {-1.0, -0.5, 0.0, 0.4, 1.0}) {
        for (const double q : {0.4, 2.0 / 3.0, 0.1}) {
          const RoughSpheres m{beta, q};
          const double I = q * sigma * sigma / 4;
          for (int k = 0; k < 50; ++k) {
            Contact2 c = random_contact(g, sigma);
            const Contact2 before = c;
            const Vec3 dr = c.pi.r - c.pj.r;
            const Vec3 n = dr * (1.0 / norm(dr));
            const Vec3 g0 = contact_velocity(c, sigma);
            const CollisionOutcome out =
                collide_rough(c.pi, c.pj, c.wi, c.wj, 0.0, kBigBox, 1.0 / kBigBox.L,
                              ConstantAlpha{alpha}, m, sigma, INFINITY, INFINITY);
            const Vec3 g1 = contact_velocity(c, sigma);
            const double scale = norm(g0) + 1;
            EXPECT_NEAR(dot(n, g1), -alpha * dot(n, g0), 1e-14 * scale);
            const Vec3 t0 = g0 - n * dot(n, g0), t1 = g1 - n * dot(n, g1);
            EXPECT_LT(norm(t1 + t0 * beta), 1e-14 * scale);
            const Vec3 p0 = before.pi.v + before.pj.v, p1 = c.pi.v + c.pj.v;
            EXPECT_LT(norm(p1 - p0), 1e-14 * scale);
            EXPECT_LT(norm(angular_momentum(c, I) - angular_momentum(before, I)),
                      1e-13 * scale * (1 + norm(c.pi.r)));
            const double e0 = energy(before, I), e1 = energy(c, I);
            EXPECT_NEAR(e0 - e1, out.loss, 1e-13 * e0);
            EXPECT_GE(out.loss, -1e-15 * e0);
            if (alpha == 1.0 && (beta == 1.0 || beta == -1.0)) {
              EXPECT_NEAR(e1, e0, 1e-14 * e0);
              EXPECT_EQ(out.loss, 0.0);
            }
            EXPECT_LT(norm(out.impulse - (c.pi.v - before.pi.v)), 1e-14 * scale);
            EXPECT_EQ(c.pi.count, 1u);
            EXPECT_EQ(c.pj.count, 1u);
          }
        }
      }
    }
  }
}

TEST(RoughCollision, BetaMinusOneIsTheSmoothCollisionBitForBit) {
  std::mt19937_64 g(11);
  for (int k = 0; k < 500; ++k) {
    Contact2 c = random_contact(g, 1.0);
    Particle si = c.pi, sj = c.pj;
    const Vec3 wi = c.wi, wj = c.wj;
    const CollisionOutcome r =
        collide_rough(c.pi, c.pj, c.wi, c.wj, 0.0, kBigBox, 1.0 / kBigBox.L, ConstantAlpha{0.7},
                      RoughSpheres{-1.0, 0.4}, 1.0, INFINITY, INFINITY);
    const CollisionOutcome s =
        collide(si, sj, 0.0, kBigBox, 1.0 / kBigBox.L, ConstantAlpha{0.7}, INFINITY, INFINITY);
    EXPECT_EQ(c.pi.v, si.v);
    EXPECT_EQ(c.pj.v, sj.v);
    EXPECT_EQ(c.wi, wi);
    EXPECT_EQ(c.wj, wj);
    EXPECT_EQ(r.impulse, s.impulse);
    EXPECT_EQ(r.loss, s.loss);
  }
}

// The tangential impulse on a head-on-free, purely sliding contact, by hand: two spheres side by
// side along y, i above j, at rest but i spinning about z with w = 1 (sigma = 1, q = 2/5). The
// bottom of i moves with w x (-1/2 y) = +1/2 x: g = (1/2, 0, 0), with no normal motion
// (u = 0: the engine never meets this case, but the rule is defined). With beta = 1:
// eta = q (1 + beta) / (2 (1 + q)) = 2/7, J = -eta g = (-1/7, 0, 0).
TEST(RoughCollision, SlidingContactByHand) {
  Contact2 c;
  c.pi.r = {0, 0.5, 0};
  c.pj.r = {0, -0.5, 0};
  c.wi = {0, 0, 1};
  const CollisionOutcome out =
      collide_rough(c.pi, c.pj, c.wi, c.wj, 0.0, kBigBox, 1.0 / kBigBox.L, ConstantAlpha{1.0},
                    RoughSpheres{1.0, 0.4}, 1.0, INFINITY, INFINITY);
  EXPECT_NEAR(out.impulse.x, -1.0 / 7, 1e-15);
  EXPECT_NEAR(c.pi.v.x, -1.0 / 7, 1e-15);
  EXPECT_NEAR(c.pj.v.x, 1.0 / 7, 1e-15);
  // dw = -(2 / (q sigma)) n x J with n = y: y x (-1/7 x) = +1/7 z -> dw_z = -5/7 for both.
  EXPECT_NEAR(c.wi.z, 1 - 5.0 / 7, 1e-15);
  EXPECT_NEAR(c.wj.z, -5.0 / 7, 1e-15);
  // After: the contact velocity is reversed, g' = -g = (-1/2, 0, 0).
  EXPECT_NEAR(contact_velocity(c, 1.0).x, -0.5, 1e-15);
}

}  // namespace
}  // namespace granshear
