// Bit-exact restart: continuing from an EngineImage gives exactly the run that never stopped.
#include <gtest/gtest.h>

#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

template <class Rule>
void check_restart(const SystemState& s0, const Rule& rule, const EngineOptions& opt = {}) {
  EventEngine<Rule> straight(s0, rule, opt);
  straight.run(s0.collisions + 20000);
  EventEngine<Rule> first(s0, rule, opt);
  first.run(s0.collisions + 10000);
  const EngineImage img = first.image();
  EventEngine<Rule> second(img, rule, opt);
  second.run(s0.collisions + 20000);
  const SystemState a = straight.state(), b = second.state();
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.image, b.image);
  const Accumulators x = straight.accumulators(), y = second.accumulators();
  EXPECT_EQ(x.energy_loss, y.energy_loss);
  EXPECT_EQ(x.virial.xy, y.virial.xy);
  EXPECT_EQ(x.kinetic.xy, y.kinetic.xy);
  // The event bookkeeping continues exactly too.
  EXPECT_EQ(straight.stats().events, second.stats().events);
  EXPECT_EQ(straight.stats().pair_tests, second.stats().pair_tests);
  for (std::size_t i = 0; i < s0.size(); ++i) {
    ASSERT_EQ(straight.collision_count(static_cast<std::int32_t>(i)),
              second.collision_count(static_cast<std::int32_t>(i)));
  }
}

TEST(Restart, ElasticUnsheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.0, 1, 2), ConstantAlpha{1.0});
}
TEST(Restart, InelasticSheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.8, 2, 2), ConstantAlpha{0.7});
}
TEST(Restart, RenumberedSheared) {
  // Internal renumbering at every strain wrap: the image speaks original ids and restores the
  // numbering, so the continued run is still exactly the straight one.
  EngineOptions opt;
  opt.renumber = 1;
  opt.rebase_every_collisions = 3000;
  check_restart(testing::melted_fluid(500, 0.25, 0.8, 4, 2), ConstantAlpha{0.8}, opt);
}
TEST(Restart, ImageIsInOriginalOrder) {
  // state() and image() agree sphere by sphere whatever the internal numbering.
  EngineOptions opt;
  opt.renumber = 1;
  const SystemState s0 = testing::melted_fluid(500, 0.25, 0.8, 5, 2);
  EventEngine<ConstantAlpha> e(s0, ConstantAlpha{0.8}, opt);
  e.run(s0.collisions + 15000);
  const EngineImage img = e.image();
  const SystemState st = e.state();
  ASSERT_EQ(img.particles.size(), st.size());
  for (std::size_t i = 0; i < st.size(); ++i) {
    // (v_x may differ by a Lees-Edwards jump: the record is at the sphere's own local time.)
    EXPECT_EQ(img.particles[i].v.y, st.v[i].y) << i;
    EXPECT_EQ(img.particles[i].v.z, st.v[i].z) << i;
    EXPECT_EQ(img.particles[i].count, e.collision_count(static_cast<std::int32_t>(i)));
  }
}
TEST(Restart, TcModelSheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.8, 3, 2), TCModel{0.5, 1e-3});
}
TEST(Restart, VelocityDependentSheared) {
  check_restart(testing::melted_fluid(500, 0.25, 0.8, 6, 2),
                VelocityDependentAlpha{0.6, 1.0, 0.2, 0.1});
}

}  // namespace
}  // namespace granshear
