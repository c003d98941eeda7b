// Initial states: FCC geometry, exact temperature, zero momentum, the shear profile.
#include <gtest/gtest.h>

#include "engine/initial_state.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

TEST(InitialState, FccCellsOnlyFor4MCubed) {
  EXPECT_EQ(fcc_cells(500), 5);
  EXPECT_EQ(fcc_cells(13500), 15);
  EXPECT_EQ(fcc_cells(4), 1);
  EXPECT_FALSE(fcc_cells(501).has_value());
  EXPECT_FALSE(fcc_cells(1000).has_value());
  EXPECT_THROW(fcc_lattice(1000, 0.25), std::invalid_argument);
  EXPECT_THROW(fcc_lattice(500, 1.5), std::invalid_argument);
}

TEST(InitialState, FccHasTheRightDensityAndSpacing) {
  const SystemState s = fcc_lattice(500, 0.25);
  EXPECT_NEAR(s.L, std::cbrt(2000.0), 1e-12);
  // Nearest-neighbour distance of FCC: b / sqrt(2), b = L / M.
  SystemState t = s;
  EXPECT_NEAR(testing::min_pair_distance(t), s.L / 5 / std::sqrt(2.0), 1e-12);
  for (const auto& r : s.r) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(r[a], -0.5 * s.L);
      EXPECT_LT(r[a], 0.5 * s.L);
    }
  }
}

TEST(InitialState, MaxwellVelocitiesHaveExactTemperatureAndNoMomentum) {
  SystemState s = fcc_lattice(500, 0.25);
  maxwell_velocities(s, 1.7, 42);
  EXPECT_NEAR(profile_temperature(s), 1.7, 1e-13);
  const Vec3 p = testing::total_momentum(s);
  EXPECT_NEAR(norm(p), 0.0, 1e-12);
  // Same seed, same velocities; another seed, others.
  SystemState s2 = fcc_lattice(500, 0.25);
  maxwell_velocities(s2, 1.7, 42);
  EXPECT_EQ(s.v, s2.v);
  maxwell_velocities(s2, 1.7, 43);
  EXPECT_NE(s.v, s2.v);
}

TEST(InitialState, ShearProfileKeepsPeculiarVelocities) {
  SystemState s = fcc_lattice(108, 0.25);
  maxwell_velocities(s, 1.0, 1);
  const auto before = s.v;
  set_shear_rate(s, 0.8);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s.v[i].x - 0.8 * s.r[i].y, before[i].x, 1e-14);
  }
  EXPECT_NEAR(profile_temperature(s), 1.0, 1e-13);
}

}  // namespace
}  // namespace granshear
