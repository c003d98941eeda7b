// The collision-rule registry (rules/registry.hpp): names, parameters, the round trip through a
// checkpoint's values, and a run of the velocity-dependent rule from a configuration (straight
// and stopped + resumed from its checkpoint, bit for bit the same).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "io/checkpoint_file.hpp"
#include "io/config.hpp"
#include "rules/registry.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "simulation/simulation.hpp"
#include "unit/io_test_support.hpp"

namespace granshear {
namespace {

TEST(RuleRegistry, NamesAreUniqueAndMakeTheirRule) {
  std::set<std::string_view> seen;
  for (const auto n : Rules::names()) {
    EXPECT_TRUE(seen.insert(n).second) << n;
    const auto r = Rules::make(n);
    ASSERT_TRUE(r) << n;
    EXPECT_EQ(rule_name(*r), n);
  }
  EXPECT_EQ(seen.size(), Rules::size);
  EXPECT_FALSE(Rules::make("no-such-rule"));
}

TEST(RuleRegistry, ValuesRoundTrip) {
  for (const AnyRule& r : {AnyRule(ConstantAlpha{0.7}), AnyRule(TCModel{0.5, 1e-3}),
                           AnyRule(VelocityDependentAlpha{0.6, 2.0, 0.3, 0.1})}) {
    const std::vector<double> v = rule_values(r);
    const auto back = rule_from_values(rule_name(r), v);
    ASSERT_TRUE(back);
    EXPECT_EQ(*back, r);
    std::vector<double> fewer(v.begin(), v.end() - 1);
    EXPECT_FALSE(rule_from_values(rule_name(r), fewer));
  }
  EXPECT_EQ(rule_values(AnyRule(VelocityDependentAlpha{0.6, 2.0, 0.3, 0.1})),
            (std::vector<double>{0.6, 2.0, 0.3, 0.1}));
}

TEST(RuleRegistry, CheckpointSectionsRoundTripAndRefuseUnknownRules) {
  io::CheckpointBuilder b;
  simulation::put_rule(b, VelocityDependentAlpha{0.6, 2.0, 0.3, 0.1});
  const auto r = io::CheckpointReader::from_bytes(b.bytes(), "ckpt");
  EXPECT_EQ(simulation::get_rule(r, "ckpt"), AnyRule(VelocityDependentAlpha{0.6, 2.0, 0.3, 0.1}));

  io::CheckpointBuilder bad;
  bad.put("rule", "sticky");
  bad.put("rule_parameters", std::vector<double>{0.5});
  try {
    simulation::get_rule(io::CheckpointReader::from_bytes(bad.bytes(), "ckpt"), "ckpt");
    ADD_FAILURE() << "an unknown rule was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ckpt: collision rule 'sticky' is unknown to this build"),
              std::string::npos)
        << e.what();
  }
  io::CheckpointBuilder short_values;
  short_values.put("rule", "tc");
  short_values.put("rule_parameters", std::vector<double>{0.5});
  EXPECT_THROW(
      simulation::get_rule(io::CheckpointReader::from_bytes(short_values.bytes(), "ckpt"), "ckpt"),
      std::runtime_error);
}

const std::string kRun = R"(
[system]
N = 500
density = 0.25
seed = 3
[[stage]]
name = "heat"
collisions = 5000
[[stage]]
name = "cool"
rule = "velocity-dependent"
alpha = 0.6
v_ref = 0.5
v_exponent = 0.5
alpha_min = 0.2
shear_rate = 0.5
collisions = 30000
[output]
every_collisions = 2000
checkpoint_every_collisions = 4000
h5md = false
xyz = false
)";

simulation::RunOptions quiet(const std::filesystem::path& dir) {
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  return o;
}

// A run of the velocity-dependent rule from a configuration: it runs, records the rule in its
// checkpoint and resumes bit for bit; the rule is in force (a constant alpha = alpha0 differs).
TEST(RuleRegistry, VelocityDependentRunResumesBitForBit) {
  io::test::TempDir tmp;
  const io::RunConfig cfg = io::parse_config(kRun);
  ASSERT_EQ(simulation::Simulation::create(cfg, quiet(tmp / "straight")).run(), 0);

  simulation::RunOptions stop = quiet(tmp / "stopped");
  stop.stop_at_collisions = 21000;
  EXPECT_NE(simulation::Simulation::create(cfg, stop).run(), 0);
  const io::CheckpointReader ck(tmp / "stopped" / "checkpoint.bin");
  EXPECT_EQ(ck.get_string("rule"), "velocity-dependent");
  EXPECT_EQ(ck.get_vector<double>("rule_parameters"), (std::vector<double>{0.6, 0.5, 0.5, 0.2}));
  ASSERT_EQ(simulation::Simulation::resume(quiet(tmp / "stopped")).run(), 0);

  const std::string a = io::test::slurp(tmp / "straight" / "timeseries.csv");
  EXPECT_EQ(a, io::test::slurp(tmp / "stopped" / "timeseries.csv"));
  EXPECT_NE(io::test::slurp(tmp / "straight" / "config.toml").find("rule = \"velocity-dependent\""),
            std::string::npos);

  // The rule is in force: the same run under a constant alpha = 0.6 differs.
  std::string text = kRun;
  const std::string rule_keys =
      "rule = \"velocity-dependent\"\nalpha = 0.6\nv_ref = 0.5\nv_exponent = 0.5\nalpha_min = "
      "0.2\n";
  ASSERT_NE(text.find(rule_keys), std::string::npos);
  text.replace(text.find(rule_keys), rule_keys.size(), "alpha = 0.6\n");
  const io::RunConfig constant = io::parse_config(text);
  ASSERT_EQ(simulation::Simulation::create(constant, quiet(tmp / "constant")).run(), 0);
  EXPECT_NE(a, io::test::slurp(tmp / "constant" / "timeseries.csv"));
}

}  // namespace
}  // namespace granshear
