// The neighbour-shell engine (EventEngine<Rule, Model, true>, src/engine/neighbour_shells.hpp,
// docs/engine.md) beyond the oracle comparison (tests/physics/engine_oracle_test.cpp): the lists'
// invariants checked by brute force along runs, the refused cell image and options, and the same
// physics as the cell engine over a long run (collision rate and pressure of the same fluid).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

using ShellEngine = EventEngine<ConstantAlpha, SmoothSpheres, true>;

// Every few collisions: the lists symmetric, every sphere inside its shell, every pair whose
// centres are within sigma + skin listed (EventEngine::check_shells, O(N^2)), no overlaps.
void check_along(ShellEngine& e, int steps, int per_step) {
  for (int k = 0; k < steps; ++k) {
    e.run(e.collisions() + static_cast<std::uint64_t>(per_step));
    const std::string bad = e.check_shells();
    ASSERT_EQ(bad, "") << "after " << e.collisions() << " collisions";
  }
  EXPECT_GT(testing::min_pair_distance(e.state()), 1 - 1e-9);
  EXPECT_GT(e.stats().crossings, 0u);  // shells were left and rebuilt
}

TEST(Shells, InvariantsUnshearedDense) {
  ShellEngine e(testing::melted_fluid(500, 0.85, 0.0, 61), ConstantAlpha{1.0},
                testing::shell_options(0.3, 0.1));
  check_along(e, 40, 250);
  EXPECT_GT(e.mean_shell_neighbours(), 5);
  EXPECT_LT(e.mean_shell_neighbours(), 15);
}
TEST(Shells, InvariantsShearedInelasticAcrossWraps) {
  ShellEngine e(testing::melted_fluid(500, 0.6, 1.0, 62), ConstantAlpha{0.7},
                testing::shell_options(0.4, 0.3, 900));
  check_along(e, 40, 250);
  EXPECT_GT(e.time(), 0.5);  // a = 1 from strain 0: the run crossed the wrap at strain 1/2
  EXPECT_GE(e.stats().rebuilds, 2u);
}
TEST(Shells, InvariantsStrongShearSmallSkin) {
  ShellEngine e(testing::melted_fluid(500, 0.5, 4.0, 63), ConstantAlpha{0.9},
                testing::shell_options(0.1, 1.0));
  check_along(e, 30, 250);
}

// The shell engine and the cell engine run the same fluid: over 200 collisions per sphere the
// collision rates and the collisional pressures agree (different round-off makes the trajectories
// part, not the statistics; each estimate has a relative error of ~1 %).
TEST(Shells, SameStatisticsAsCellEngine) {
  const SystemState s0 = testing::melted_fluid(2048, 0.85, 0.0, 64);
  EventEngine<ConstantAlpha> cells(s0, ConstantAlpha{1.0});
  ShellEngine sh(s0, ConstantAlpha{1.0}, testing::shell_options(0.3, 0.1));
  const std::uint64_t target = 200 * s0.size();
  cells.run(target);
  sh.run(target);
  const double rate_c = static_cast<double>(cells.collisions()) / cells.time();
  const double rate_s = static_cast<double>(sh.collisions()) / sh.time();
  EXPECT_NEAR(rate_s / rate_c, 1.0, 0.03);
  const Accumulators ac = cells.accumulators(), as = sh.accumulators();
  const double pc = ac.virial.xx + ac.virial.yy + ac.virial.zz;
  const double ps = as.virial.xx + as.virial.yy + as.virial.zz;
  EXPECT_NEAR((ps / as.time) / (pc / ac.time), 1.0, 0.03);
  EXPECT_LT(sh.stats().pair_tests / static_cast<double>(sh.collisions()),
            0.5 * cells.stats().pair_tests / static_cast<double>(cells.collisions()));
}

TEST(Shells, RefusesCellImagesAndBadOptions) {
  const SystemState s0 = testing::melted_fluid(500, 0.85, 0.0, 65, 2);
  ShellEngine e(s0, ConstantAlpha{1.0}, testing::shell_options(0.3, 0.1));
  EXPECT_EQ(e.image().shell_centre.size(), s0.size());  // (bit-exact restarts: engine_restart_test)
  EventEngine<ConstantAlpha> cells(s0, ConstantAlpha{1.0});
  EXPECT_THROW(ShellEngine(cells.image(), ConstantAlpha{1.0}), std::invalid_argument);
  for (double bad : {0.0, -0.1, 0.6}) {
    try {
      ShellEngine x(s0, ConstantAlpha{1.0}, testing::shell_options(bad, 0.1));
      ADD_FAILURE() << "skin " << bad << " accepted";
    } catch (const std::invalid_argument& err) {
      EXPECT_NE(std::string(err.what()).find("shell_skin"), std::string::npos) << err.what();
      EXPECT_NE(std::string(err.what()).find("(0, 0.5]"), std::string::npos) << err.what();
    }
  }
  try {
    ShellEngine x(s0, ConstantAlpha{1.0}, testing::shell_options(0.3, 0.0));
    ADD_FAILURE() << "span 0 accepted";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("shell_strain_span"), std::string::npos) << err.what();
  }
  EXPECT_EQ(cells.check_shells(), "");
  EXPECT_EQ(cells.mean_shell_neighbours(), 0.0);
}

}  // namespace
}  // namespace granshear
