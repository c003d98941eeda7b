// No overlaps, ever: after 1e6 collisions at n = 0.25 and n = 0.85 and under shear, every pair
// distance is >= sigma to round-off. Checked by brute force over all pairs several times.
#include <gtest/gtest.h>

#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

void run_and_check(double density, double shear_rate, double alpha, std::uint64_t seed) {
  const SystemState s0 = testing::melted_fluid(500, density, shear_rate, seed, 0);
  EventEngine<ConstantAlpha> e(s0, ConstantAlpha{alpha});
  for (int k = 1; k <= 10; ++k) {
    ASSERT_EQ(e.run(100000ull * k), StopReason::kCollisions);
    // Round-off tolerance: positions are O(L) ~ 10, so contact is resolved to ~1e-14.
    EXPECT_GE(testing::min_pair_distance(e.state()), 1.0 - 1e-10) << "after " << e.collisions();
  }
  EXPECT_EQ(e.collisions(), 1000000u);
}

TEST(NoOverlap, DiluteElastic) {
  run_and_check(0.25, 0.0, 1.0, 21);
}
TEST(NoOverlap, DenseElastic) {
  run_and_check(0.85, 0.0, 1.0, 22);
}
TEST(NoOverlap, ShearedInelastic) {
  run_and_check(0.25, 1.0, 0.7, 23);
}
TEST(NoOverlap, ShearedDenseInelastic) {
  run_and_check(0.85, 1.0, 0.8, 24);
}

}  // namespace
}  // namespace granshear
