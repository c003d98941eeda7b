// The whole-state overlap check (simulation/state_check.hpp): the cell search equals the O(N^2)
// search on sheared and unsheared states, and a planted overlap is found, also across the
// sliding Lees-Edwards boundary.
#include <gtest/gtest.h>

#include <random>

#include "core/lees_edwards.hpp"
#include "simulation/state_check.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear::simulation {
namespace {

SystemState random_state(std::size_t n, double L, double a, double strain, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5 * L, 0.5 * L);
  SystemState s;
  s.L = L;
  s.shear_rate = a;
  s.strain = strain;
  for (std::size_t i = 0; i < n; ++i) {
    s.r.push_back({u(rng), u(rng), u(rng)});
    s.v.push_back({0, 0, 0});
  }
  return s;
}

TEST(StateCheck, CellSearchEqualsAllPairs) {
  for (double strain : {0.0, 0.1234, -0.49, 0.5}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const SystemState s = random_state(400, 9.3, strain == 0 ? 0 : 0.8, strain, seed);
      std::uint64_t pairs = 0;
      EXPECT_EQ(min_pair_distance(s, &pairs), min_pair_distance_all(s))
          << "strain " << strain << " seed " << seed;
      EXPECT_LT(pairs, 400u * 399u / 2u);
    }
  }
  // Tiny box: every pair.
  const SystemState t = random_state(20, 2.5, 0.5, 0.3, 4);
  EXPECT_EQ(min_pair_distance(t), min_pair_distance_all(t));
}

TEST(StateCheck, MeltedFluidHasNoOverlap) {
  const SystemState s = testing::melted_fluid(500, 0.5, 1.0, 5, 10);
  EXPECT_FALSE(find_overlap(s));
  EXPECT_GE(min_pair_distance(s), 1.0 - 1e-10);
  EXPECT_EQ(min_pair_distance(s), min_pair_distance_all(s));
}

TEST(StateCheck, PlantedOverlapsAreFound) {
  SystemState s = testing::melted_fluid(500, 0.25, 0.0, 6, 10);
  ASSERT_FALSE(find_overlap(s));
  // Grain 17 moved next to grain 3, inside the box.
  SystemState a = s;
  a.r[17] = a.r[3] + Vec3{0.6, 0.0, 0.0};
  LeesEdwards le{a.L, 0, 0};
  wrap_into_cell(a.r[17], a.v[17], le, 0, nullptr);
  auto o = find_overlap(a);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->i, 3u);
  EXPECT_EQ(o->j, 17u);
  EXPECT_NEAR(o->distance, 0.6, 1e-12);
  // Across the sheared y boundary: grain 40 just below the top face, grain 41 just above the
  // bottom face, displaced in x by the Lees-Edwards offset.
  SystemState b;
  b.L = s.L;
  b.shear_rate = 0.5;
  b.strain = 0.3;
  const double L = b.L;
  LeesEdwards leb{L, 0.5, 0.3};
  Vec3 above{0.0, 0.5 * L + 0.2, 1.0}, v;       // 0.4 above grain 0, outside the cell
  wrap_into_cell(above, v, leb, 0.3, nullptr);  // re-enters at the bottom, shifted in x
  b.r = {{0.0, 0.5 * L - 0.2, 1.0}, above, {3.0, 0.0, 1.0}};
  b.v.assign(3, Vec3{});
  ASSERT_LT(b.r[1].y, 0.0);
  ASSERT_GT(std::fabs(b.r[1].x), 1.0);  // far away in the primary cell's x
  EXPECT_NEAR(min_pair_distance_all(b), 0.4, 1e-9);
  o = find_overlap(b);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->i, 0u);
  EXPECT_EQ(o->j, 1u);
  EXPECT_NEAR(o->distance, 0.4, 1e-9);
  // Touching spheres (a snapshot at a collision) are accepted.
  SystemState c = s;
  c.r.resize(2);
  c.v.resize(2);
  c.r[0] = {0, 0, 0};
  c.r[1] = {1.0 - 1e-13, 0, 0};
  EXPECT_FALSE(find_overlap(c));
}

}  // namespace
}  // namespace granshear::simulation
