// Bit-exact restart: continuing from an EngineImage gives exactly the run that never stopped.
#include <gtest/gtest.h>

#include "rules/tc_model.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

template <class Rule>
void check_restart(const SystemState& s0, const Rule& rule) {
  EventEngine<Rule> straight(s0, rule);
  straight.run(s0.collisions + 20000);
  EventEngine<Rule> first(s0, rule);
  first.run(s0.collisions + 10000);
  const EngineImage img = first.image();
  EventEngine<Rule> second(img, rule);
  second.run(s0.collisions + 20000);
  const SystemState a = straight.state(), b = second.state();
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.image, b.image);
  const Accumulators x = straight.accumulators(), y = second.accumulators();
  EXPECT_EQ(x.energy_loss, y.energy_loss);
  EXPECT_EQ(x.virial.xy, y.virial.xy);
}

TEST(Restart, ElasticUnsheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.0, 1, 2), ConstantAlpha{1.0});
}
TEST(Restart, InelasticSheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.8, 2, 2), ConstantAlpha{0.7});
}
TEST(Restart, TcModelSheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.8, 3, 2), TCModel{0.5, 1e-3});
}

}  // namespace
}  // namespace granshear
