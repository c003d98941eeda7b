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

// Hard disks (d = 2): the hexagonal and square lattices and planar Maxwell velocities.
namespace granshear {
namespace {

TEST(InitialState2D, LatticesFillTheSquareAtTheDensity) {
  ASSERT_TRUE(hexagonal_cells(780));
  EXPECT_EQ(*hexagonal_cells(780), (std::pair<int, int>{26, 30}));
  EXPECT_EQ(*hexagonal_cells(56), (std::pair<int, int>{7, 8}));
  EXPECT_FALSE(hexagonal_cells(781));
  EXPECT_FALSE(square_cells(780));
  for (const bool hex : {true, false}) {
    const std::int64_t n = hex ? 780 : 784;
    const SystemState s = hex ? hexagonal_lattice(n, 0.6) : square_lattice(n, 0.6);
    ASSERT_EQ(s.size(), static_cast<std::size_t>(n));
    EXPECT_DOUBLE_EQ(s.L, std::sqrt(n / 0.6));
    double dmin = 1e9;
    for (std::size_t i = 0; i < s.size(); ++i) {
      EXPECT_EQ(s.r[i].z, 0.0);
      EXPECT_GE(s.r[i].x, -s.L / 2);
      EXPECT_LT(s.r[i].x, s.L / 2);
      EXPECT_GE(s.r[i].y, -s.L / 2);
      EXPECT_LT(s.r[i].y, s.L / 2);
      for (std::size_t j = i + 1; j < s.size(); ++j) {
        Vec3 d = s.r[i] - s.r[j];
        d.x -= s.L * std::round(d.x / s.L);
        d.y -= s.L * std::round(d.y / s.L);
        dmin = std::min(dmin, norm(d));
      }
    }
    // Hexagonal 26 x 30: along a row or to the next (hexagonal_nearest()); square: L / 28.
    const double expected = hex ? hexagonal_nearest(26, 30, s.L) : s.L / 28;
    EXPECT_NEAR(dmin, expected, 1e-12);
    EXPECT_GT(dmin, 1.0);
  }
  EXPECT_THROW(hexagonal_lattice(26, 0.5), std::invalid_argument);  // 13 x 2: rows overlap
  EXPECT_THROW(square_lattice(400, 1.0), std::invalid_argument);
  EXPECT_THROW(square_lattice(401, 0.5), std::invalid_argument);
}

TEST(InitialState2D, PlanarMaxwellVelocities) {
  SystemState s = hexagonal_lattice(780, 0.5);
  maxwell_velocities(s, 1.7, 5, 2);
  Vec3 p;
  double sum2 = 0;
  for (const Vec3& v : s.v) {
    EXPECT_EQ(v.z, 0.0);
    p += v;
    sum2 += norm2(v);
  }
  EXPECT_NEAR(norm(p), 0.0, 1e-10);
  EXPECT_NEAR(sum2, 2.0 * 779 * 1.7, 1e-9);
  EXPECT_NEAR(profile_temperature(s, 2), 1.7, 1e-12);
  EXPECT_THROW(maxwell_velocities(s, 1.0, 5, 4), std::invalid_argument);
}

}  // namespace
}  // namespace granshear

namespace granshear {
namespace {

// The disk engine refuses a state that is not in the plane.
TEST(InitialState2D, DiskEngineRefusesGrainsOutOfThePlane) {
  SystemState s = square_lattice(64, 0.3);
  maxwell_velocities(s, 1.0, 2, 2);
  EXPECT_NO_THROW((EventEngine<ConstantAlpha, SmoothDisks>(s, ConstantAlpha{1.0})));
  SystemState bad = s;
  bad.v[5].z = 1e-3;
  EXPECT_THROW((EventEngine<ConstantAlpha, SmoothDisks>(bad, ConstantAlpha{1.0})),
               std::invalid_argument);
  bad = s;
  bad.r[7].z = 0.25;
  EXPECT_THROW((EventEngine<ConstantAlpha, SmoothDisks>(bad, ConstantAlpha{1.0})),
               std::invalid_argument);
}

}  // namespace
}  // namespace granshear
