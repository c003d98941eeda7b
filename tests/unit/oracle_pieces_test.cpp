// The oracle's own pieces (src/oracle/brute_force_engine.hpp) against cases computed by hand:
// the contact root, a head-on pair across the sheared y boundary, an image sweeping in along x,
// the collision rule, the restitution rules and the comparison modulo the images. The engine is
// run on the two hand-computed boundary cases too.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/event_engine.hpp"
#include "oracle/brute_force_engine.hpp"
#include "rules/constant_alpha.hpp"
#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"

namespace granshear::oracle {
namespace {

TEST(OracleRoot, HeadOnGrazingMissRecedingOverlap) {
  // Head on: gap 2 closed at speed 1.
  EXPECT_DOUBLE_EQ(contact_root({3, 0, 0}, {-1, 0, 0}, 1.0), 2.0);
  // Impact parameter 0.6: contact when the along-line distance is sqrt(1 - 0.36) = 0.8.
  EXPECT_NEAR(contact_root({3, 0.6, 0}, {-1, 0, 0}, 1.0), 2.2, 1e-15);
  // Impact parameter 2 > sigma: a miss.
  EXPECT_EQ(contact_root({3, 2, 0}, {-1, 0, 0}, 1.0), kNone);
  // Receding and at rest.
  EXPECT_EQ(contact_root({3, 0, 0}, {1, 0, 0}, 1.0), kNone);
  EXPECT_EQ(contact_root({3, 0, 0}, {0, 0, 0}, 1.0), kNone);
  // Overlapping (round-off) and approaching: at once; overlapping and receding: never.
  EXPECT_EQ(contact_root({0.999, 0, 0}, {-1, 0, 0}, 1.0), 0.0);
  EXPECT_EQ(contact_root({0.999, 0, 0}, {1, 0, 0}, 1.0), kNone);
  // Other diameter: sigma = 2, gap 3 at speed 3.
  EXPECT_DOUBLE_EQ(contact_root({0, 0, -5}, {0, 0, 3}, 2.0), 1.0);
}

// Box L = 10, shear a = 0.1 (image velocity a L = 1), offset delta(t) = 2 + t.
// Sphere 0 at (0, 4, 0) moving up at 1; sphere 1 at (-2, -4, 0) with v = (-1, -1, 0). The image
// of 1 above the cell is at (-2 - t + delta(t), -4 - t + 10, 0) = (0, 6 - t, 0): it moves straight
// down at 1. Head on along y: gap 2 - 1 = 1 closed at speed 2, contact at t = 0.5.
SystemState across_sheared_boundary() {
  SystemState s;
  s.L = 10;
  s.shear_rate = 0.1;
  s.strain = 0.2;
  s.time = 0;
  s.r = {{0, 4, 0}, {-2, -4, 0}};
  s.v = {{0, 1, 0}, {-1, -1, 0}};
  s.image = {{0, 0, 0}, {0, 0, 0}};
  return s;
}

TEST(OracleContact, HeadOnAcrossTheShearedBoundary) {
  const SystemState s = across_sheared_boundary();
  const Box box{s.L, s.shear_rate, s.strain * s.L, 0};
  const PairContact pc = earliest_contact(s.r[0], s.v[0], s.r[1], s.v[1], box, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(pc.tau, 0.5);
  EXPECT_EQ(pc.image, (Image{0, 1, 0}));
  // The largest relative speed component over the rows n_y = 0, 1, 2 is 2 (along y).
  EXPECT_DOUBLE_EQ(pc.horizon, 9.0 / 2.0);

  for (const double alpha : {1.0, 0.5}) {
    BruteForceOracle o(s, restitution_of(ConstantAlpha{alpha}));
    Collision c;
    ASSERT_TRUE(o.next_collision(c));
    EXPECT_EQ(c.i, 0);
    EXPECT_EQ(c.j, 1);
    EXPECT_DOUBLE_EQ(c.time, 0.5);
    EXPECT_EQ(c.image, (Image{0, 1, 0}));
    // n = (0, -1, 0), n.v_ij = -2: the y velocities change by (1 + alpha).
    EXPECT_DOUBLE_EQ(o.velocity(0).y, 1 - (1 + alpha));
    EXPECT_DOUBLE_EQ(o.velocity(1).y, -1 + (1 + alpha));
    EXPECT_DOUBLE_EQ(o.velocity(0).x, 0);
    EXPECT_DOUBLE_EQ(o.velocity(1).x, -1);
    EXPECT_DOUBLE_EQ(c.loss, 0.25 * (1 - alpha * alpha) * 4);
    EXPECT_DOUBLE_EQ(o.position(0).y, 4.5);
    EXPECT_DOUBLE_EQ(o.position(1).y, -4.5);
    EXPECT_DOUBLE_EQ(o.position(1).x, -2.5);
  }

  // The fast engine on the same case.
  EventEngine<ConstantAlpha> e(s, ConstantAlpha{0.5});
  ASSERT_EQ(e.run(1), StopReason::kCollisions);
  EXPECT_NEAR(e.time(), 0.5, 1e-14);
  const SystemState after = e.state();
  EXPECT_NEAR(after.v[0].y, -0.5, 1e-14);
  EXPECT_NEAR(after.v[1].y, 0.5, 1e-14);
}

// Two spheres at rest in the lab frame, L = 10, a = 1 (images move at 10 in x), delta0 = 0:
// sphere 0 at (0, 4.7, 0), sphere 1 at (3, -4.8, 0), whose image above is at (3 + 10 t, 5.2, 0).
// The image n_x = -1, at (-7 + 10 t, 5.2, 0), sweeps in: the y gap is 0.5, so contact when
// 7 - 10 t = sqrt(1 - 0.25), t = 0.613. The horizon is (L - sigma) / 20 = 0.45 (row n_y = 2 moves
// at 20): the oracle must step there once and find the contact in the next search.
TEST(OracleContact, ImageSweepingInAlongX) {
  SystemState s;
  s.L = 10;
  s.shear_rate = 1;
  s.r = {{0, 4.7, 0}, {3, -4.8, 0}};
  s.v = {{0, 0, 0}, {0, 0, 0}};
  s.image = {{0, 0, 0}, {0, 0, 0}};
  const double t_contact = (7 - std::sqrt(0.75)) / 10;
  BruteForceOracle o(s, restitution_of(ConstantAlpha{1.0}));
  Collision c;
  ASSERT_TRUE(o.next_collision(c));
  EXPECT_NEAR(c.time, t_contact, 1e-15);
  EXPECT_EQ(c.image, (Image{-1, 1, 0}));
  // Elastic: the normal component of the relative velocity (-10, 0, 0) is reversed.
  const Vec3 nhat{std::sqrt(0.75), -0.5, 0};
  const double u = -10 * nhat.x;
  EXPECT_NEAR(o.velocity(0).x, -u * nhat.x, 1e-13);
  EXPECT_NEAR(o.velocity(0).y, -u * nhat.y, 1e-13);
  EXPECT_NEAR(o.velocity(1).x, u * nhat.x, 1e-13);
  EXPECT_NEAR(o.velocity(1).y, u * nhat.y, 1e-13);

  EventEngine<ConstantAlpha> e(s, ConstantAlpha{1.0});
  ASSERT_EQ(e.run(1), StopReason::kCollisions);
  EXPECT_NEAR(e.time(), t_contact, 1e-14);
  const SystemState after = e.state();
  EXPECT_NEAR(after.v[0].x, o.velocity(0).x, 1e-12);
  EXPECT_NEAR(after.v[0].y, o.velocity(0).y, 1e-12);
}

// Two spheres that never meet (unsheared, parallel flights 3 apart in y): the oracle steps by its
// horizon (L - sigma) / |v_ij| and gives up at the limit.
TEST(OracleContact, NeverMeetingStopsAtTheLimit) {
  SystemState s;
  s.L = 10;
  s.r = {{0, 0, 0}, {0, 3, 0}};
  s.v = {{5, 0, 0}, {-5, 0, 0}};
  BruteForceOracle o(s, restitution_of(ConstantAlpha{1.0}));
  Collision c;
  EXPECT_FALSE(o.next_collision(c, 50.0));
  EXPECT_GE(o.time(), 50.0);
  EXPECT_EQ(o.collisions(), 0u);
  // Unfolded: no wrapping, sphere 0 has flown 250 in x.
  EXPECT_NEAR(o.position(0).x, 5 * o.time(), 1e-9);
}

TEST(OracleRules, RestitutionWrittenAgain) {
  const Restitution c = restitution_of(ConstantAlpha{0.7});
  EXPECT_EQ(c(3.0, 0.0, 0.0), 0.7);
  const Restitution tc = restitution_of(TCModel{0.6, 0.01});
  EXPECT_EQ(tc(1.0, 0.005, 1.0), 1.0);   // i collided within tc
  EXPECT_EQ(tc(1.0, 1.0, 0.009), 1.0);   // j did
  EXPECT_EQ(tc(1.0, 0.02, kNone), 0.6);  // neither
  const Restitution vd = restitution_of(VelocityDependentAlpha{0.7, 2.0, 0.5, 0.1});
  EXPECT_DOUBLE_EQ(vd(2.0, 0, 0), 0.7);            // alpha0 at v_ref
  EXPECT_DOUBLE_EQ(vd(0.5, 0, 0), 1 - 0.3 * 0.5);  // (1/4)^(1/2) = 1/2
  EXPECT_DOUBLE_EQ(vd(0.0, 0, 0), 1.0);            // slow: elastic
  EXPECT_DOUBLE_EQ(vd(2000.0, 0, 0), 0.1);         // clamped at alpha_min
}

TEST(OracleCompare, DifferenceModuloImages) {
  const Box box{10, 0.1, 2, 0};  // delta(t) = 2 + t
  // An unfolded sphere one cell up and two across in z, at t = 3 (delta = 5).
  const Vec3 r_cell{1, 2, 3}, v_cell{0.5, 0, 0};
  const Vec3 r_unf{1 + 5 + 30, 2 + 10, 3 - 20};
  const Vec3 v_unf{0.5 + 1, 0, 0};
  const ImageDifference d = difference_modulo_images(r_unf, v_unf, r_cell, v_cell, box, 3.0);
  EXPECT_EQ(d.ny, 1);
  EXPECT_EQ(d.nz, -2);
  EXPECT_NEAR(norm(d.dr), 0, 1e-13);
  EXPECT_NEAR(norm(d.dv), 0, 1e-15);
}

TEST(OracleSetup, RejectsBadInput) {
  SystemState s;
  s.L = 1.5;
  s.r = {{0, 0, 0}, {0.5, 0.5, 0.5}};
  s.v = {{0, 0, 0}, {0, 0, 0}};
  EXPECT_THROW(BruteForceOracle(s, Restitution{}), std::invalid_argument);
  s.L = 10;
  s.r.resize(1);
  s.v.resize(1);
  EXPECT_THROW(BruteForceOracle(s, Restitution{}), std::invalid_argument);
}

}  // namespace
}  // namespace granshear::oracle
