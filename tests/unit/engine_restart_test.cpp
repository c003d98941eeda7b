// Bit-exact restart: continuing from an EngineImage gives exactly the run that never stopped.
#include <gtest/gtest.h>

#include <string>

#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

template <class Rule, bool Shells = false>
void check_restart(const SystemState& s0, const Rule& rule, const EngineOptions& opt = {},
                   std::uint64_t at = 10000) {
  using Engine = EventEngine<Rule, SmoothSpheres, Shells>;
  Engine straight(s0, rule, opt);
  straight.run(s0.collisions + 20000);
  Engine first(s0, rule, opt);
  first.run(s0.collisions + at);
  const EngineImage img = first.image();
  Engine second(img, rule, opt);
  if constexpr (Shells) {
    // The lists are rebuilt with the content they had (check_shells: symmetric, complete).
    EXPECT_EQ(second.check_shells(), "");
    EXPECT_EQ(second.mean_shell_neighbours(), first.mean_shell_neighbours());
  }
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

// The neighbour-shell engine (docs/engine.md): its image holds the shells' centres and build
// times, from which the lists are rebuilt; the continued run is the straight one bit for bit.
TEST(Restart, ShellsDenseElastic) {
  check_restart<ConstantAlpha, true>(testing::melted_fluid(500, 0.85, 0.0, 71, 2),
                                     ConstantAlpha{1.0}, testing::shell_options(0.5, 1.0));
}
TEST(Restart, ShellsDenseShearedInelastic) {
  // Sheared with a short shell life (windows that differ from shell to shell) and rebases.
  for (std::uint64_t at : {3333u, 10000u, 15001u}) {
    check_restart<ConstantAlpha, true>(testing::melted_fluid(500, 0.85, 1.0, 72, 2),
                                       ConstantAlpha{0.7}, testing::shell_options(0.4, 0.05, 4000),
                                       at);
  }
}
TEST(Restart, ShellsShearedRenumberedTcModel) {
  EngineOptions opt = testing::shell_options(0.3, 1.0);
  opt.renumber = 1;
  check_restart<TCModel, true>(testing::melted_fluid(500, 0.7, 2.0, 73, 2), TCModel{0.6, 1e-3},
                               opt);
}
TEST(Restart, ShellsStaticOffsetNegativeShear) {
  SystemState s0 = testing::melted_fluid(500, 0.85, 0.0, 74, 2);
  s0.strain = 0.2;  // a static Lees-Edwards offset, then a negative shear rate
  check_restart<ConstantAlpha, true>(s0, ConstantAlpha{1.0}, testing::shell_options(0.5, 1.0));
  s0.shear_rate = -1.5;
  check_restart<ConstantAlpha, true>(s0, ConstantAlpha{0.8}, testing::shell_options(0.5, 0.1));
}
TEST(Restart, ShellImageOptionsAndEngineKind) {
  // The image carries the skin and span its lists were built with (the restoring engine's
  // options do not change them); an image continues only in the engine kind that wrote it.
  const SystemState s0 = testing::melted_fluid(500, 0.85, 0.0, 75, 2);
  using Shells = EventEngine<ConstantAlpha, SmoothSpheres, true>;
  Shells a(s0, ConstantAlpha{1.0}, testing::shell_options(0.3, 1.0));
  a.run(s0.collisions + 5000);
  const EngineImage img = a.image();
  EXPECT_EQ(img.shell_centre.size(), s0.size());
  EXPECT_EQ(img.shell_skin, 0.3);
  Shells b(img, ConstantAlpha{1.0}, testing::shell_options(0.5, 1.0));
  EXPECT_EQ(b.mean_shell_neighbours(), a.mean_shell_neighbours());
  a.run(s0.collisions + 9000);
  b.run(s0.collisions + 9000);
  EXPECT_EQ(a.state().r, b.state().r);
  try {
    EventEngine<ConstantAlpha> c(img, ConstantAlpha{1.0});
    ADD_FAILURE() << "cell engine continued a shell image";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("neighbour-shell engine"), std::string::npos) << e.what();
  }
  EventEngine<ConstantAlpha> cells(s0, ConstantAlpha{1.0});
  try {
    Shells d(cells.image(), ConstantAlpha{1.0});
    ADD_FAILURE() << "shell engine continued a cell image";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cell engine"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(cells.image().shell_centre.empty());
  // A damaged shell centre: the lists rebuilt from it fail the checksum.
  EngineImage bad = img;
  bad.shell_centre[7].x += 0.2;
  bad.shell_centre[8].x -= 0.2;
  EXPECT_THROW(Shells(bad, ConstantAlpha{1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace granshear
