// Collision rule: exact momentum conservation and the energy loss (1/4)(1 - alpha^2)(q.v_ij)^2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/rng.hpp"
#include "engine/collision.hpp"
#include "rules/constant_alpha.hpp"
#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"

namespace granshear {
namespace {

// Two spheres in contact with random approaching velocities in a large box (no images involved).
struct ContactPair {
  Particle a, b;
};
ContactPair random_contact(Rng& rng) {
  for (;;) {
    Vec3 q{rng.normal(), rng.normal(), rng.normal()};
    q *= 1.0 / norm(q);
    ContactPair c;
    c.a.r = q * 0.5;
    c.b.r = q * -0.5;
    c.a.v = {rng.normal(), rng.normal(), rng.normal()};
    c.b.v = {rng.normal(), rng.normal(), rng.normal()};
    if (dot(q, c.a.v - c.b.v) < 0) return c;
  }
}

TEST(Collision, ConservesMomentumAndLosesTheExactEnergy) {
  Rng rng(3);
  const LeesEdwards le{100.0, 0.0, 0.0};
  for (double alpha : {1.0, 0.9, 0.7, 0.3}) {
    for (int k = 0; k < 1000; ++k) {
      ContactPair c = random_contact(rng);
      const Vec3 p0 = c.a.v + c.b.v;
      const double e0 = 0.5 * (norm2(c.a.v) + norm2(c.b.v));
      const Vec3 q = (c.a.r - c.b.r) * (1.0 / norm(c.a.r - c.b.r));
      const double un = dot(q, c.a.v - c.b.v);
      const CollisionOutcome out =
          collide(c.a, c.b, 0.0, le, 1.0 / le.L, ConstantAlpha{alpha}, INFINITY, INFINITY);
      const Vec3 p1 = c.a.v + c.b.v;
      const double e1 = 0.5 * (norm2(c.a.v) + norm2(c.b.v));
      // Momentum: exact up to the round-off of adding and subtracting the same impulse.
      EXPECT_NEAR(p1.x, p0.x, 1e-14);
      EXPECT_NEAR(p1.y, p0.y, 1e-14);
      EXPECT_NEAR(p1.z, p0.z, 1e-14);
      // Energy: the loss formula, and the books balance, to round-off of O(1) numbers.
      const double expected = 0.25 * (1 - alpha * alpha) * un * un;
      EXPECT_NEAR(out.loss, expected, 1e-14 * (1 + expected));
      EXPECT_NEAR(e0 - e1, expected, 1e-13);
      // Normal relative velocity reversed and scaled by alpha.
      EXPECT_NEAR(dot(q, c.a.v - c.b.v), -alpha * un, 1e-13);
      EXPECT_EQ(c.a.count, 1u);
      EXPECT_EQ(c.b.count, 1u);
    }
  }
}

TEST(Collision, TangentialVelocityUnchanged) {
  Rng rng(4);
  const LeesEdwards le{100.0, 0.0, 0.0};
  ContactPair c = random_contact(rng);
  const Vec3 q = (c.a.r - c.b.r) * (1.0 / norm(c.a.r - c.b.r));
  const Vec3 g0 = c.a.v - c.b.v;
  const Vec3 t0 = g0 - q * dot(q, g0);
  collide(c.a, c.b, 0.0, le, 0.01, ConstantAlpha{0.5}, INFINITY, INFINITY);
  const Vec3 g1 = c.a.v - c.b.v;
  const Vec3 t1 = g1 - q * dot(q, g1);
  EXPECT_NEAR(norm(t1 - t0), 0.0, 1e-14);
}

TEST(CollisionRules, TCModelIsElasticWithinTc) {
  const TCModel tc{0.5, 1e-3};
  EXPECT_EQ(tc.restitution({1.0, 5e-4, 1.0}), 1.0);
  EXPECT_EQ(tc.restitution({1.0, 1.0, 5e-4}), 1.0);
  EXPECT_EQ(tc.restitution({1.0, 2e-3, 2e-3}), 0.5);
  EXPECT_EQ(tc.restitution({1.0, INFINITY, INFINITY}), 0.5);
}

TEST(CollisionRules, VelocityDependentAlphaIsMonotoneAndBounded) {
  const VelocityDependentAlpha r{0.7, 1.0, 0.2, 0.05};
  EXPECT_NEAR(r.restitution({1.0, 0, 0}), 0.7, 1e-15);
  double prev = 1.0;
  for (double v = 1e-6; v < 1e6; v *= 3) {
    const double a = r.restitution({v, 0, 0});
    EXPECT_LE(a, prev);
    EXPECT_GE(a, 0.05);
    EXPECT_LE(a, 1.0);
    prev = a;
  }
}

// A collision under the velocity-dependent rule: the normal relative velocity is reversed and
// scaled by alpha(v_n) = max(alpha_min, 1 - (1 - alpha0) (v_n / v_ref)^p) of its own impact
// speed v_n, the energy loss is (1/4)(1 - alpha(v_n)^2) v_n^2, and momentum is conserved.
TEST(Collision, VelocityDependentRestitutionIsAlphaOfTheImpactSpeed) {
  Rng rng(5);
  const LeesEdwards le{100.0, 0.0, 0.0};
  const VelocityDependentAlpha rule{0.6, 1.5, 0.4, 0.2};
  double lowest = 1, highest = 0;
  for (int k = 0; k < 2000; ++k) {
    ContactPair c = random_contact(rng);
    const double scale = std::exp(rng.uniform() * 8 - 4);  // impact speeds over e^-4 .. e^4
    c.a.v *= scale;
    c.b.v *= scale;
    const Vec3 p0 = c.a.v + c.b.v;
    const Vec3 q = (c.a.r - c.b.r) * (1.0 / norm(c.a.r - c.b.r));
    const double un = dot(q, c.a.v - c.b.v);
    const double vn = -un;
    const double expected =
        std::max(0.2, std::min(1.0, 1.0 - (1.0 - 0.6) * std::pow(vn / 1.5, 0.4)));
    const CollisionOutcome out = collide(c.a, c.b, 0.0, le, 1.0 / le.L, rule, INFINITY, INFINITY);
    EXPECT_NEAR(out.alpha, expected, 1e-15);
    EXPECT_NEAR(dot(q, c.a.v - c.b.v) / vn, expected, 1e-10);  // round-off of slow impacts
    EXPECT_NEAR(out.loss, 0.25 * (1 - expected * expected) * vn * vn, 1e-13 * (1 + vn * vn));
    const Vec3 p1 = c.a.v + c.b.v;
    EXPECT_NEAR(norm(p1 - p0), 0.0, 1e-13 * scale);
    lowest = std::min(lowest, out.alpha);
    highest = std::max(highest, out.alpha);
  }
  // The sample spans the law: nearly elastic slow impacts, the floor alpha_min for fast ones.
  EXPECT_GT(highest, 0.9);
  EXPECT_EQ(lowest, 0.2);
  // At the reference speed: alpha0.
  EXPECT_NEAR(rule.restitution({1.5, 0, 0}), 0.6, 1e-15);
}

}  // namespace
}  // namespace granshear
