// The fast engine against the brute-force oracle: the same initial state must give the same
// collisions (pairs, and times to 1e-9) for 1e4 events, with and without shear, elastic and
// inelastic. Both engines share the kinematic kernels and predictions are pure functions of the
// two records, so in practice the sequences agree bit for bit; 1e-9 is the tolerance.
// Any missed or spurious collision (a cell, queue or invalidation bug) changes the next pair.
#include <gtest/gtest.h>

#include "oracle/brute_force_engine.hpp"
#include "rules/tc_model.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

template <class Rule>
void compare_with_oracle(const SystemState& s, const Rule& rule, int events,
                         const EngineOptions& opt = {}) {
  EventEngine<Rule> fast(s, rule, opt);
  BruteForceEngine<Rule> slow(s, rule, opt);  // the same rebasing schedule
  for (int k = 0; k < events; ++k) {
    CollisionRecord ref;
    ASSERT_TRUE(slow.next_collision(ref));
    ASSERT_EQ(fast.run(fast.collisions() + 1), StopReason::kCollisions);
    // The fast engine does not report pairs directly; the pair is identified by the two spheres
    // whose collision counters moved.
    ASSERT_NEAR(fast.time(), ref.time, 1e-9 * std::max(1.0, std::fabs(ref.time))) << "event " << k;
    ASSERT_EQ(fast.collision_count(ref.i), slow.particles()[ref.i].count) << "event " << k;
    ASSERT_EQ(fast.collision_count(ref.j), slow.particles()[ref.j].count) << "event " << k;
  }
  // And the whole state agrees at the end.
  const SystemState a = fast.state();
  const std::vector<Vec3> vs = slow.velocities();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec3 d = a.v[i] - vs[i];
    EXPECT_LT(norm(d), 1e-9) << "sphere " << i;
  }
}

// N = 108 = 4 * 3^3 at n = 0.25 (L = 7.56): 100 <= N <= 500 as required, small enough that the
// O(N^2) oracle does 1e4 events in well under a second.
TEST(Oracle, ElasticUnsheared) {
  compare_with_oracle(testing::melted_fluid(108, 0.25, 0.0, 11, 0), ConstantAlpha{1.0}, 10000);
}
TEST(Oracle, InelasticUnsheared) {
  compare_with_oracle(testing::melted_fluid(108, 0.25, 0.0, 12, 0), ConstantAlpha{0.7}, 10000);
}
TEST(Oracle, ElasticSheared) {
  compare_with_oracle(testing::melted_fluid(108, 0.25, 1.0, 13, 0), ConstantAlpha{1.0}, 10000);
}
TEST(Oracle, InelasticSheared) {
  compare_with_oracle(testing::melted_fluid(108, 0.25, 1.0, 14, 0), ConstantAlpha{0.7}, 10000);
}
TEST(Oracle, TcModelShearedDense) {
  compare_with_oracle(testing::melted_fluid(108, 0.6, 1.0, 15, 0), TCModel{0.6, 0.01}, 10000);
}
// The engine renumbers spheres in cell order at rebuilds (by default only for large N): the
// public ids and the collisions must not change.
EngineOptions renumbering() {
  EngineOptions opt;
  opt.renumber = 1;
  return opt;
}
TEST(Oracle, RenumberedSheared) {
  compare_with_oracle(testing::melted_fluid(108, 0.25, 1.0, 17, 0), ConstantAlpha{0.8}, 10000,
                      renumbering());
}
TEST(Oracle, RenumberedRebasingUnsheared) {
  EngineOptions opt = renumbering();
  opt.rebase_every_collisions = 700;
  compare_with_oracle(testing::melted_fluid(108, 0.5, 0.0, 18, 0), ConstantAlpha{1.0}, 10000, opt);
}

TEST(Oracle, RebasingWithoutShear) {
  // Rebase every 500 collisions: the oracle follows the same schedule.
  SystemState s = testing::melted_fluid(108, 0.25, 0.0, 16, 0);
  EngineOptions opt;
  opt.rebase_every_collisions = 500;
  EventEngine<ConstantAlpha> fast(s, ConstantAlpha{0.9}, opt);
  BruteForceEngine<ConstantAlpha> slow(s, ConstantAlpha{0.9}, opt);
  for (int k = 0; k < 5000; ++k) {
    CollisionRecord ref;
    ASSERT_TRUE(slow.next_collision(ref));
    fast.run(fast.collisions() + 1);
    ASSERT_NEAR(fast.time(), ref.time, 1e-9 * std::max(1.0, ref.time)) << "event " << k;
  }
  EXPECT_GE(fast.stats().rebuilds, 9u);
}

}  // namespace
}  // namespace granshear
