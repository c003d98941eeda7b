#include <gtest/gtest.h>

#include "io/config.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::TempDir;

const std::string kStudy = R"(
[system]
N = 13500              # FCC needs 4*M^3
density = 0.25
lattice = "fcc"
seed = 1

[[stage]]
name = "equilibrate"
alpha = 1.0
shear_rate = 0.0
collisions = 5e7

[[stage]]
name = "production"
alpha = 0.7
shear_rate = 1.0
collisions = 2e8
tc = 0.0

[output]
every_collisions = 1e5
snapshot_every_collisions = 1e7
profile_bins = 32
)";

const std::string kMinimal = R"(
[system]
N = 500
density = 0.25
[[stage]]
collisions = 1000
)";

// Expect parse_config to throw a ConfigError whose message contains every `parts`.
void expect_error(const std::string& toml, std::vector<std::string> parts,
                  const std::vector<std::string>& overrides = {}) {
  try {
    parse_config(toml, overrides, "run.toml");
    ADD_FAILURE() << "expected a ConfigError containing '" << parts.front() << "'";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("config: ", 0), 0u) << msg;
    for (const auto& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' in: " << msg;
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(IoConfig, ParsesTheStudyConfiguration) {
  const auto c = parse_config(kStudy);
  EXPECT_EQ(c.system.N, 13500);
  EXPECT_EQ(c.system.density, 0.25);
  EXPECT_FALSE(c.system.box);
  EXPECT_EQ(c.system.seed, 1u);
  EXPECT_EQ(c.system.temperature, 1.0);
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[0].name, "equilibrate");
  EXPECT_EQ(c.stages[0].collisions, 50000000u);
  EXPECT_EQ(c.stages[1].alpha, 0.7);
  EXPECT_EQ(c.stages[1].shear_rate, ShearRate::fixed(1.0));
  EXPECT_EQ(c.stages[1].collisions, 200000000u);
  EXPECT_EQ(c.output.every_collisions, 100000u);
  EXPECT_EQ(c.output.snapshot_every_collisions, 10000000u);
  EXPECT_EQ(c.output.trajectory_every_collisions, 10000000u);  // defaults to the snapshot interval
  EXPECT_EQ(c.output.checkpoint_every_collisions, 10000000u);
  EXPECT_EQ(c.output.modes, (std::vector<int>{1, 2, 3}));
  EXPECT_NEAR(c.box_length(), 37.797631496846196, 1e-12);
  EXPECT_EQ(c.find_stage("production"), 1u);
}

TEST(IoConfig, DefaultsOfAMinimalFile) {
  const auto c = parse_config(kMinimal);
  ASSERT_EQ(c.stages.size(), 1u);
  EXPECT_EQ(c.stages[0].name, "stage0");
  EXPECT_EQ(c.stages[0].alpha, 1.0);
  EXPECT_EQ(c.stages[0].shear_rate, ShearRate::fixed(0.0));
  EXPECT_EQ(c.stages[0].tc, 0.0);
  EXPECT_EQ(c.output.every_collisions, 100000u);
  EXPECT_FALSE(c.output.every_time);
  EXPECT_EQ(c.output.snapshot_every_collisions, 0u);
  EXPECT_EQ(c.output.trajectory_every_collisions, 0u);
  EXPECT_EQ(c.output.profile_bins, 32);
  EXPECT_EQ(c.output.local_flow_bins, 8);
  EXPECT_TRUE(c.output.xyz);
  EXPECT_TRUE(c.output.h5md);
  EXPECT_EQ(c.engine.cell_scheme, "cells");
  EXPECT_FALSE(c.engine.rebase_every_collisions);
}

TEST(IoConfig, EnergyBalanceShearRate) {
  const auto c =
      parse_config(replace(kStudy, "shear_rate = 1.0", "shear_rate = \"energy-balance\""));
  EXPECT_TRUE(c.stages[1].shear_rate.energy_balance);
}

// ---- one test per kind of bad input

TEST(IoConfigErrors, UnknownKey) {
  expect_error(replace(kMinimal, "N = 500", "N = 500\nNn = 3"),
               {"config: unknown key 'system.Nn'; allowed keys in [system]: N, density, box, "
                "lattice, seed, temperature, init_file",
                "(did you mean 'N'?)", "(at run.toml:"});
  expect_error(replace(kStudy, "alpha = 0.7", "alpah = 0.7"),
               {"unknown key 'stage[1] ('production').alpah'", "allowed keys in [[stage]]",
                "did you mean 'alpha'?"});
  expect_error(kMinimal + "[outptu]\nxyz = false\n",
               {"unknown key 'outptu'; allowed top-level keys", "did you mean 'output'?"});
  expect_error(kMinimal + "[output]\nsnapshots = 3\n", {"unknown key 'output.snapshots'"});
}

TEST(IoConfigErrors, WrongType) {
  expect_error(replace(kMinimal, "N = 500", "N = \"abc\""),
               {"config: system.N must be an integer, got string 'abc'"});
  expect_error(replace(kStudy, "alpha = 0.7", "alpha = \"abc\""),
               {"config: stage[1] ('production').alpha must be a number, got string 'abc'"});
  expect_error(kMinimal + "[output]\nxyz = \"yes\"\n",
               {"output.xyz must be a boolean (true or false), got string 'yes'"});
  expect_error(replace(kMinimal, "N = 500", "N = 500.5"), {"system.N must be a whole number"});
  expect_error(kMinimal + "[output]\nmodes = 1\n", {"output.modes must be an array"});
  expect_error(kMinimal + "[output]\nmodes = [1, \"x\"]\n",
               {"output.modes[1] must be a positive integer, got string 'x'"});
  expect_error(replace(kStudy, "shear_rate = 1.0", "shear_rate = true"),
               {"shear_rate must be a finite number or the string \"energy-balance\", got "
                "boolean true"});
  expect_error(replace(kStudy, "shear_rate = 1.0", "shear_rate = \"fast\""),
               {"shear_rate = 'fast' is not allowed"});
  expect_error(replace(kStudy, "alpha = 0.7", "alpha = nan"), {"must be a finite number"});
  expect_error("system = 3\n[[stage]]\ncollisions=1\n", {"'system' must be a table"});
}

TEST(IoConfigErrors, AlphaOutOfRange) {
  expect_error(replace(kStudy, "alpha = 0.7", "alpha = 1.3"),
               {"config: stage[1] ('production').alpha = 1.3 is out of range: must be in (0, 1]",
                "(at run.toml:16:9)"});
  expect_error(replace(kStudy, "alpha = 0.7", "alpha = 0"), {"alpha = 0 is out of range"});
  expect_error(replace(kStudy, "alpha = 0.7", "alpha = -0.5"), {"alpha = -0.5 is out of range"});
}

TEST(IoConfigErrors, DensityBeyondRandomClosePacking) {
  expect_error(replace(kMinimal, "density = 0.25", "density = 1.3"),
               {"system.density = 1.3 is out of range: must be in (0, 1.2]",
                "beyond random close packing", "0.64"});
  expect_error(replace(kMinimal, "density = 0.25", "density = 0"),
               {"system.density = 0 is out of range"});
  expect_error(replace(kMinimal, "density = 0.25", "box = 7.0"),
               {"system.box = 7 with N = 500 gives density", "beyond random close packing"});
}

TEST(IoConfigErrors, NNotFourMCubedForFcc) {
  expect_error(replace(kMinimal, "N = 500", "N = 13000"),
               {"system.N = 13000 is not valid for lattice 'fcc'", "4 M^3",
                "nearest valid values: 10976 (M = 14) and 13500 (M = 15)"});
  expect_error(replace(kMinimal, "N = 500", "N = 2"), {"nearest valid values: 4 (M = 1)"});
  expect_error(replace(kMinimal, "N = 500", "N = 0"),
               {"system.N = 0 is out of range: must be > 0"});
  expect_error(replace(kMinimal, "N = 500", "N = -4"), {"system.N = -4 is out of range"});
  expect_error(replace(kMinimal, "N = 500\n", ""), {"system.N is required"});
}

TEST(IoConfigErrors, ZeroOrNegativeCounts) {
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 0"),
               {"stage[0].collisions = 0 is out of range: must be > 0"});
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = -5e7"),
               {"stage[0].collisions = -5e+07 is out of range: must be > 0"});
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 1.5"),
               {"stage[0].collisions must be a whole number, got float 1.5"});
  expect_error(replace(kMinimal, "collisions = 1000", "time = -1"),
               {"stage[0].time = -1 is out of range: must be > 0"});
  expect_error(kMinimal + "[output]\nevery_collisions = 0\n",
               {"output.every_collisions = 0 is out of range: must be > 0"});
  expect_error(kMinimal + "[output]\ncheckpoint_every_collisions = -1\n",
               {"output.checkpoint_every_collisions = -1 is out of range: must be >= 0"});
  expect_error(kMinimal + "[output]\nprofile_bins = 0\n",
               {"output.profile_bins = 0 is out of range"});
  expect_error(kMinimal + "[output]\nmodes = [1, 0]\n", {"output.modes[1] = 0 is out of range"});
  expect_error(kMinimal + "[engine]\nrebase_every_collisions = 0\n",
               {"engine.rebase_every_collisions = 0 is out of range: must be > 0"});
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 1000\ntc = -1"),
               {"stage[0].tc = -1 is out of range: must be >= 0"});
}

TEST(IoConfigErrors, BothCollisionsAndTime) {
  expect_error(replace(kStudy, "collisions = 2e8", "collisions = 2e8\ntime = 100"),
               {"stage[1] ('production') gives both collisions and time; give exactly one"});
}

TEST(IoConfigErrors, NeitherCollisionsNorTime) {
  expect_error(replace(kStudy, "collisions = 2e8\n", ""),
               {"stage[1] ('production') gives neither collisions nor time"});
}

TEST(IoConfigErrors, MissingStage) {
  expect_error("[system]\nN = 500\ndensity = 0.25\n",
               {"config: no [[stage]] given; at least one stage is required"});
  expect_error("[system]\nN = 500\ndensity = 0.25\n[stage]\ncollisions = 5\n",
               {"'stage' must be an array of tables: write [[stage]]"});
}

TEST(IoConfigErrors, DuplicateStageName) {
  expect_error(replace(kStudy, "name = \"production\"", "name = \"equilibrate\""),
               {"duplicate stage name 'equilibrate': stage[0] and stage[1]"});
  // An explicit name equal to another stage's default name.
  expect_error(kMinimal + "[[stage]]\nname = \"stage0\"\ncollisions = 5\n",
               {"duplicate stage name 'stage0'"});
  expect_error(replace(kStudy, "name = \"production\"", "name = \"12\""),
               {"name = '12' is not allowed"});
}

TEST(IoConfigErrors, BothDensityAndBox) {
  expect_error(replace(kMinimal, "density = 0.25", "density = 0.25\nbox = 12.6"),
               {"system.density and system.box are both given; give exactly one"});
  expect_error(replace(kMinimal, "density = 0.25\n", ""),
               {"neither system.density nor system.box is given"});
}

TEST(IoConfigErrors, BothSamplingIntervals) {
  expect_error(kMinimal + "[output]\nevery_collisions = 10\nevery_time = 1.0\n",
               {"output.every_collisions and output.every_time are both given"});
}

TEST(IoConfigErrors, UnsupportedChoices) {
  expect_error(replace(kStudy, "lattice = \"fcc\"", "lattice = \"bcc\""),
               {"system.lattice = 'bcc' is not supported: allowed values: 'fcc'"});
  expect_error(kMinimal + "[engine]\ncell_scheme = \"shells\"\n",
               {"engine.cell_scheme = 'shells' is not supported"});
}

TEST(IoConfigEngine, NeighbourShellsKeys) {
  const RunConfig d = parse_config(kMinimal);
  EXPECT_EQ(d.engine.neighbour_shells, "auto");
  EXPECT_EQ(d.engine.shell_skin, 0.5);
  for (const char* v : {"auto", "on", "off"}) {
    const RunConfig c =
        parse_config(kMinimal + "[engine]\nneighbour_shells = \"" + v + "\"\nshell_skin = 0.25\n");
    EXPECT_EQ(c.engine.neighbour_shells, v);
    EXPECT_EQ(c.engine.shell_skin, 0.25);
  }
  expect_error(kMinimal + "[engine]\nneighbour_shells = \"yes\"\n",
               {"engine.neighbour_shells = 'yes'", "allowed values: 'auto', 'on', 'off'"});
  expect_error(kMinimal + "[engine]\nneighbour_shells = 1\n",
               {"engine.neighbour_shells must be a string"});
  expect_error(
      replace(kMinimal, "N = 500", "N = 500\nmodel = \"rough\"") +
          "[engine]\nneighbour_shells = \"on\"\n",
      {"engine.neighbour_shells = 'on'", "rough spheres", "allowed values here: 'auto', 'off'"});
  for (const char* bad : {"0", "-0.1", "0.51"}) {
    expect_error(kMinimal + "[engine]\nshell_skin = " + bad + "\n",
                 {std::string("engine.shell_skin = ") + bad, "(0, 0.5]"});
  }
}

TEST(IoConfigErrors, SyntaxErrorWithFileLineColumn) {
  expect_error("[system]\nN = 500\ndensity = = 0.25\n", {"config: run.toml:3:", "syntax error"});
}

TEST(IoConfigErrors, BadOverride) {
  expect_error(kStudy, {"config: bad override 'system.N'", "expected key=value"}, {"system.N"});
  expect_error(kStudy, {"unknown key 'system.Nn'; allowed keys in [system]: N, density"},
               {"system.Nn=500"});
  expect_error(kStudy, {"unknown key 'stage[1] ('production').alpah'"},
               {"stage.production.alpah=0.6"});
  expect_error(kStudy, {"there is no stage named 'prod'", "0 'equilibrate', 1 'production'"},
               {"stage.prod.alpha=0.6"});
  expect_error(kStudy, {"there is no stage 2 (indices start at 0"}, {"stage.2.alpha=0.6"});
  expect_error(kStudy, {"unknown section 'sytem'", "did you mean 'system'?"}, {"sytem.N=500"});
  expect_error(kStudy, {"is not a TOML value"}, {"output.modes=[1, 2"});
  expect_error(kStudy, {"the value is empty"}, {"system.N="});
  // A valid override of an invalid value is reported like the file's own error.
  expect_error(kStudy,
               {"stage[1] ('production').alpha = 1.3 is out of range: must be in (0, 1]",
                "(from --set stage.1.alpha=1.3)"},
               {"stage.1.alpha=1.3"});
}

// ---- overrides

TEST(IoConfigOverrides, ByKeyStageNameAndIndex) {
  const auto c = parse_config(
      kStudy, {"system.N=500", "stage.production.alpha=0.6", "stage.0.collisions=1e6",
               "output.modes=[1, 2]", "stage.1.shear_rate=energy-balance", "output.xyz=false",
               "system.init_file=../state.xyz", "engine.rebase_every_collisions=1000"});
  EXPECT_EQ(c.system.N, 500);
  EXPECT_EQ(c.stages[1].alpha, 0.6);
  EXPECT_EQ(c.stages[0].collisions, 1000000u);
  EXPECT_EQ(c.output.modes, (std::vector<int>{1, 2}));
  EXPECT_TRUE(c.stages[1].shear_rate.energy_balance);
  EXPECT_FALSE(c.output.xyz);
  EXPECT_EQ(c.system.init_file, "../state.xyz");
  EXPECT_EQ(c.engine.rebase_every_collisions, 1000u);
  // Default stage names select unnamed stages.
  const auto m = parse_config(kMinimal, {"stage.stage0.alpha=0.9"});
  EXPECT_EQ(m.stages[0].alpha, 0.9);
}

TEST(IoConfigOverrides, ApplyToTable) {
  toml::table t = toml::parse(std::string_view(kMinimal), std::string_view("m.toml"));
  apply_override(t, "output.every_time = 2.5");
  EXPECT_EQ(t["output"]["every_time"].value<double>(), 2.5);
  apply_override(t, "stage.0.name=\"warm-up\"");
  EXPECT_EQ(t["stage"][0]["name"].value<std::string>(), "warm-up");
}

// ---- writing back

TEST(IoConfigToToml, RoundTripGivesAnEqualConfig) {
  for (const auto& text :
       {kStudy, kMinimal,
        replace(replace(kStudy, "shear_rate = 1.0", "shear_rate = \"energy-balance\""),
                "collisions = 2e8", "time = 0.1"),
        std::string(kMinimal) + "[output]\nevery_time = 0.1\nmodes = [4, 1]\nh5md = false\n"
                                "trajectory_every_collisions = 7\n[engine]\n"
                                "rebase_every_collisions = 123\n",
        std::string(kMinimal) + "[engine]\nneighbour_shells = \"off\"\nshell_skin = 0.3\n"}) {
    RunConfig c = parse_config(text);
    c.system.temperature = 0.1 + 0.2;  // a double that needs 17 digits
    c.system.seed = 9223372036854775807ull;
    const std::string out = to_toml(c, {{"command", "granshear run x.toml --set a=b"}});
    const auto back = parse_config(out, {}, "config.toml");
    EXPECT_EQ(back, c) << out;
    EXPECT_EQ(back.meta.at("command"), "granshear run x.toml --set a=b");
    EXPECT_EQ(back.meta.at("seed"), "9223372036854775807");
    EXPECT_FALSE(back.meta.at("version").empty());
    EXPECT_TRUE(back.meta.count("git_describe"));
    EXPECT_EQ(to_toml(back, {{"command", "granshear run x.toml --set a=b"}}), out);
  }
}

TEST(IoConfigToToml, LinesAreEscapedAndNumbersShortWhereExact) {
  // A path with a quote, a backslash and a tab; a key that must be quoted.
  const std::string path = "/tmp/a \"b\"\\c\td.xyz";
  const std::string text = toml_line("init_file", path) + toml_line("odd key", std::string("x")) +
                           toml_line("alpha", 0.7) + toml_line("third", 0.1 + 0.2) +
                           toml_line("big", 5e7) + toml_line("n", std::int64_t{13500});
  EXPECT_NE(text.find("alpha = 0.7\n"), std::string::npos) << text;
  EXPECT_NE(text.find("big = 5e+07\n"), std::string::npos) << text;
  const toml::table t = toml::parse(text);
  EXPECT_EQ(t["init_file"].value<std::string>(), path) << text;
  EXPECT_EQ(t["odd key"].value<std::string>(), "x") << text;
  EXPECT_EQ(t["alpha"].value<double>(), 0.7);
  EXPECT_EQ(t["third"].value<double>(), 0.1 + 0.2) << text;
  EXPECT_EQ(t["n"].value<std::int64_t>(), 13500);
}

TEST(IoConfigToToml, FillsEveryDefault) {
  const std::string out = to_toml(parse_config(kMinimal));
  for (const char* k : {"[meta]",
                        "version = ",
                        "git_describe = ",
                        "[system]",
                        "N = 500",
                        "density = 0.25",
                        "lattice = \"fcc\"",
                        "seed = 1",
                        "temperature = 1.0",
                        "[[stage]]",
                        "name = \"stage0\"",
                        "alpha = 1.0",
                        "shear_rate = 0.0",
                        "collisions = 1000",
                        "tc = 0.0",
                        "[output]",
                        "every_collisions = 100000",
                        "snapshot_every_collisions = 0",
                        "trajectory_every_collisions = 0",
                        "checkpoint_every_collisions = 10000000",
                        "profile_bins = 32",
                        "local_flow_bins = 8",
                        "modes = [ 1, 2, 3 ]",
                        "xyz = true",
                        "h5md = true",
                        "[engine]",
                        "cell_scheme = \"cells\""}) {
    EXPECT_NE(out.find(k), std::string::npos) << k << "\n" << out;
  }
}

// ---- files and initial states

TEST(IoConfigFiles, LoadResolvesInitFileRelativeToTheConfig) {
  TempDir dir;
  std::filesystem::create_directories(dir / "cfg");
  test::spit(dir / "cfg" / "run.toml",
             "[system]\ninit_file = \"../state.xyz\"\n[[stage]]\ncollisions = 10\n");
  const auto c = load_config(dir / "cfg" / "run.toml");
  EXPECT_EQ(c.system.init_file, (dir / "state.xyz").lexically_normal().string());
  EXPECT_FALSE(c.system.N);
  EXPECT_THROW(c.box_length(), ConfigError);

  Snapshot s;
  s.L = 10;
  s.r.resize(100);
  s.v.resize(100);
  RunConfig r = c;
  resolve_initial_state(r, s);
  EXPECT_EQ(r.system.N, 100);
  EXPECT_EQ(r.system.box, 10.0);
  EXPECT_EQ(r.box_length(), 10.0);
  EXPECT_EQ(parse_config(to_toml(r)), r);

  RunConfig wrong = c;
  wrong.system.N = 50;
  EXPECT_THROW(resolve_initial_state(wrong, s), ConfigError);
  wrong = c;
  wrong.system.density = 0.2;
  try {
    resolve_initial_state(wrong, s);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("has density N / L^3 = 0.1"), std::string::npos)
        << e.what();
  }
}

TEST(IoConfigFiles, UnreadableFileIsAConfigError) {
  try {
    load_config("/nonexistent/run.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/run.toml: No such file or directory"),
              std::string::npos)
        << e.what();
  }
}

TEST(IoConfigFiles, SyntaxErrorNamesThePath) {
  TempDir dir;
  const auto p = dir / "bad.toml";
  test::spit(p, "[system\nN = 5\n");
  try {
    load_config(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":1:"), std::string::npos) << e.what();
  }
}

// --- collision rules (rules/registry.hpp) -----------------------------------------------------

const std::string kVelocityDependent = R"(
[system]
N = 500
density = 0.25
[[stage]]
name = "cool"
rule = "velocity-dependent"
alpha = 0.6
v_ref = 2.0
v_exponent = 0.4
alpha_min = 0.1
collisions = 1000
)";

TEST(IoConfigRules, AlphaAndTcSelectTheRulesAsBefore) {
  const auto c = parse_config(kStudy);
  EXPECT_EQ(c.stages[1].rule, "constant");
  EXPECT_EQ(stage_rule(c.stages[1]), AnyRule(ConstantAlpha{0.7}));
  const auto t = parse_config(replace(kStudy, "tc = 0.0", "tc = 1e-3"));
  EXPECT_EQ(t.stages[1].rule, "tc");
  EXPECT_EQ(stage_rule(t.stages[1]), AnyRule(TCModel{0.7, 1e-3}));
  EXPECT_TRUE(t.stages[1].rule_parameters.empty());
  // The same, named explicitly.
  EXPECT_EQ(parse_config(replace(kStudy, "tc = 0.0", "tc = 1e-3\nrule = \"tc\"")), t);
  EXPECT_EQ(parse_config(replace(kStudy, "tc = 0.0", "rule = \"constant\"")), c);
}

TEST(IoConfigRules, VelocityDependentRuleWithItsParameters) {
  const auto c = parse_config(kVelocityDependent);
  const StageConfig& s = c.stages[0];
  EXPECT_EQ(s.rule, "velocity-dependent");
  EXPECT_EQ(s.alpha, 0.6);
  EXPECT_EQ(stage_rule(s), AnyRule(VelocityDependentAlpha{0.6, 2.0, 0.4, 0.1}));
  // Defaults: those of the rule (v_ref = 1, p = 0.2, alpha_min = 0.05).
  const auto d = parse_config(
      replace(replace(replace(kVelocityDependent, "v_ref = 2.0\n", ""), "v_exponent = 0.4\n", ""),
              "alpha_min = 0.1\n", ""));
  EXPECT_EQ(stage_rule(d.stages[0]), AnyRule(VelocityDependentAlpha{0.6, 1.0, 0.2, 0.05}));
  // Round trip through the effective configuration, and the key in it.
  const std::string out = to_toml(c);
  EXPECT_NE(out.find("rule = \"velocity-dependent\""), std::string::npos) << out;
  EXPECT_NE(out.find("v_exponent = 0.4"), std::string::npos) << out;
  EXPECT_EQ(parse_config(out), c);
  EXPECT_NE(to_toml(parse_config(kMinimal)).find("rule = \"constant\""), std::string::npos);
  // Overrides reach the rule and its parameters.
  const auto o = parse_config(
      kMinimal, {"stage.0.rule=velocity-dependent", "stage.0.alpha=0.8", "stage.stage0.v_ref=3"});
  EXPECT_EQ(stage_rule(o.stages[0]), AnyRule(VelocityDependentAlpha{0.8, 3.0, 0.2, 0.05}));
}

TEST(IoConfigRules, BadRulesAndParametersAreRefused) {
  expect_error(replace(kVelocityDependent, "\"velocity-dependent\"", "\"velocity\""),
               {"stage[0] ('cool').rule = 'velocity' is not a collision rule: allowed values: "
                "constant, tc, velocity-dependent",
                "(at run.toml:"});
  expect_error(replace(kVelocityDependent, "\"velocity-dependent\"", "3"),
               {"stage[0] ('cool').rule must be a string"});
  expect_error(replace(kVelocityDependent, "v_ref = 2.0", "v_ref = 0"),
               {"stage[0] ('cool').v_ref = 0 is out of range: must be > 0"});
  expect_error(replace(kVelocityDependent, "v_exponent = 0.4", "v_exponent = -1"),
               {"stage[0] ('cool').v_exponent = -1 is out of range: must be in (0, 10]"});
  expect_error(replace(kVelocityDependent, "alpha_min = 0.1", "alpha_min = 0.9"),
               {"stage[0] ('cool').alpha_min = 0.9 is out of range: must be <= alpha"});
  expect_error(
      replace(replace(kVelocityDependent, "alpha_min = 0.1\n", ""), "alpha = 0.6", "alpha = 0.01"),
      {"stage[0] ('cool').alpha_min = 0.05 (the default) is out of range: must be <= "
       "alpha"});
  expect_error(replace(kVelocityDependent, "alpha = 0.6", "alpha = 1.5"),
               {"stage[0] ('cool').alpha = 1.5 is out of range: must be in (0, 1]"});
  // A parameter of another rule, tc with another rule, rule 'tc' without tc.
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 1000\nv_ref = 2"),
               {"stage[0].v_ref = 2 is a parameter of rule 'velocity-dependent', but this "
                "stage's rule is 'constant'"});
  expect_error(replace(kVelocityDependent, "v_ref = 2.0", "tc = 1e-3"),
               {"stage[0] ('cool').tc = 0.001 turns on the TC model (rule 'tc')"});
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 1000\nrule = \"tc\""),
               {"stage[0].rule = 'tc' needs stage[0].tc (must be > 0)"});
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 1000\nrule = \"tc\"\ntc = 0"),
               {"stage[0].tc = 0 is out of range: must be > 0 with rule 'tc'"});
  expect_error(
      replace(kMinimal, "collisions = 1000", "collisions = 1000\nrule = \"constant\"\ntc = 1"),
      {"stage[0].tc = 1 turns on the TC model"});
  // The energy balance of the theory needs one alpha.
  expect_error(replace(kVelocityDependent, "collisions = 1000",
                       "collisions = 1000\nshear_rate = \"energy-balance\""),
               {"stage[0] ('cool').shear_rate = 'energy-balance' is not allowed with rule "
                "'velocity-dependent'"});
  // Overrides are checked the same way.
  expect_error(kMinimal,
               {"stage[0].rule = 'constnat' is not a collision rule", "(did you mean 'constant'?)"},
               {"stage.0.rule=constnat"});
}

}  // namespace
}  // namespace granshear::io

namespace granshear::io {
namespace {

// Rough spheres (docs/configuration.md, "Rough spheres"): the keys, their defaults, the round
// trip through the effective configuration, overrides, and every bad value refused naming the
// key, the value and what is allowed.
TEST(IoConfigRough, KeysDefaultsAndRoundTrip) {
  const std::string rough = replace(kMinimal, "N = 500", "N = 500\nmodel = \"rough\"");
  const auto c = parse_config(rough);
  EXPECT_TRUE(c.system.rough());
  EXPECT_EQ(c.system.inertia_q, 0.4);
  EXPECT_EQ(c.system.initial_rotational_temperature(), c.system.temperature);
  EXPECT_EQ(c.stages[0].beta, 1.0);
  EXPECT_EQ(stage_rough_model(c.system, c.stages[0]), (RoughSpheres{1.0, 0.4}));
  const std::string out = to_toml(c);
  EXPECT_NE(out.find("model = \"rough\""), std::string::npos) << out;
  EXPECT_NE(out.find("beta = 1.0"), std::string::npos) << out;
  EXPECT_EQ(parse_config(out), c);
  const auto o = parse_config(
      rough, {"stage.0.beta=-0.25", "system.inertia_q=0.5", "system.rotational_temperature=0"});
  EXPECT_EQ(stage_rough_model(o.system, o.stages[0]), (RoughSpheres{-0.25, 0.5}));
  EXPECT_EQ(o.system.initial_rotational_temperature(), 0.0);
  EXPECT_EQ(parse_config(to_toml(o)), o);
  // A smooth configuration is written as before the keys existed.
  const std::string smooth = to_toml(parse_config(kMinimal));
  EXPECT_EQ(smooth.find("model"), std::string::npos) << smooth;
  EXPECT_EQ(smooth.find("beta"), std::string::npos) << smooth;
}

TEST(IoConfigRough, BadValuesAreRefused) {
  const std::string rough = replace(kMinimal, "N = 500", "N = 500\nmodel = \"rough\"");
  expect_error(
      rough,
      {"stage[0].beta = 1.5 is out of range: must be in [-1, 1]", "(from --set stage.0.beta=1.5)"},
      {"stage.0.beta=1.5"});
  expect_error(replace(kMinimal, "collisions = 1000", "collisions = 1000\nbeta = 0.5"),
               {"stage[0].beta = 0.5 is the tangential restitution of rough spheres, but "
                "system.model = 'smooth'"});
  expect_error(
      replace(rough, "collisions = 1000", "collisions = 1000\nshear_rate = \"energy-balance\""),
      {"stage[0].shear_rate = 'energy-balance' is not allowed with system.model = "
       "'rough'"});
  expect_error(replace(kMinimal, "N = 500", "N = 500\nmodel = \"rugged\""),
               {"system.model = 'rugged' is not a grain model: allowed values: smooth, rough"});
  expect_error(replace(kMinimal, "N = 500", "N = 500\ninertia_q = 0.3"),
               {"system.inertia_q = 0.3 is a parameter of the rough-sphere model"});
  expect_error(replace(rough, "model = \"rough\"", "model = \"rough\"\ninertia_q = 0"),
               {"system.inertia_q = 0 is out of range: must be in (0, 2/3]"});
  expect_error(replace(rough, "model = \"rough\"", "model = \"rough\"\ninertia_q = 0.7"),
               {"system.inertia_q = 0.7 is out of range"});
  expect_error(
      replace(rough, "model = \"rough\"", "model = \"rough\"\nrotational_temperature = -1"),
      {"system.rotational_temperature = -1 is out of range: must be >= 0"});
}

}  // namespace
}  // namespace granshear::io

// Hard disks (system.dimension = 2, docs/two-dimensions.md).
namespace granshear::io {
namespace {

const std::string kDisks = R"(
[system]
dimension = 2
N = 780
area_fraction = 0.4
[[stage]]
alpha = 0.9
shear_rate = "energy-balance"
collisions = 1000
)";

TEST(IoConfigDisks, AreaFractionDensityAndBox) {
  const RunConfig c = parse_config(kDisks);
  EXPECT_EQ(c.system.dimension, 2);
  EXPECT_EQ(c.system.lattice, "hexagonal");
  ASSERT_TRUE(c.system.density);
  EXPECT_DOUBLE_EQ(*c.system.density, 4 * 0.4 / M_PI);
  EXPECT_DOUBLE_EQ(c.box_length(), std::sqrt(780 / *c.system.density));
  // The written configuration reads back equal, and says dimension = 2.
  const std::string again = to_toml(c);
  EXPECT_NE(again.find("dimension = 2"), std::string::npos) << again;
  EXPECT_EQ(parse_config(again), c);
  const RunConfig sq =
      parse_config(replace(replace(kDisks, "N = 780", "N = 400\nlattice = \"square\""),
                           "area_fraction = 0.4", "box = 25"));
  EXPECT_EQ(sq.system.lattice, "square");
  EXPECT_DOUBLE_EQ(sq.box_length(), 25.0);
  // Spheres are unchanged: no dimension key written.
  EXPECT_EQ(to_toml(parse_config(kMinimal)).find("dimension"), std::string::npos);
}

TEST(IoConfigDisksErrors, BadDimension) {
  expect_error(replace(kMinimal, "N = 500", "N = 500\ndimension = 4"),
               {"system.dimension = 4", "allowed values: 2 (hard disks), 3"});
  expect_error(replace(kMinimal, "N = 500", "N = 500\ndimension = 1"), {"system.dimension = 1"});
  expect_error(replace(kMinimal, "N = 500", "N = 500\ndimension = \"2\""),
               {"system.dimension must be an integer"});
}

TEST(IoConfigDisksErrors, LatticeThatDoesNotFitTheDimension) {
  expect_error(replace(kDisks, "N = 780", "N = 780\nlattice = \"fcc\""),
               {"system.lattice = 'fcc'", "allowed values with dimension = 2: hexagonal, square",
                "3-D lattice"});
  expect_error(replace(kMinimal, "N = 500", "N = 500\nlattice = \"hexagonal\""),
               {"system.lattice = 'hexagonal'", "2-D lattice", "'fcc'", "dimension = 2"});
  expect_error(replace(kDisks, "N = 780", "N = 780\nlattice = \"hexagnal\""),
               {"system.lattice = 'hexagnal'", "did you mean 'hexagonal'"});
  expect_error(replace(kDisks, "N = 780", "N = 781"),
               {"system.N = 781", "lattice 'hexagonal'", "M_y even"});
  expect_error(replace(kDisks, "N = 780", "N = 780\nlattice = \"square\""),
               {"system.N = 780", "lattice 'square'", "M^2"});
  // 2 x 13 rows far apart: the disks of a row overlap.
  expect_error(replace(kDisks, "N = 780", "N = 26"), {"system.N = 26", "overlap"});
}

TEST(IoConfigDisksErrors, ThreeDimensionalKeysInATwoDimensionalRun) {
  expect_error(replace(kDisks, "N = 780", "N = 780\nmodel = \"rough\""),
               {"system.model = 'rough'", "not available in 2-D", "smooth"});
  expect_error(replace(kDisks, "N = 780", "N = 780\ninertia_q = 0.4"),
               {"system.inertia_q = 0.4", "rough spheres", "not available in 2-D"});
  expect_error(replace(kDisks, "N = 780", "N = 780\nrotational_temperature = 1"),
               {"system.rotational_temperature", "not available in 2-D"});
  expect_error(kDisks + "beta = 0.5\n", {"beta", "rough spheres"});
  // init_file is a 2-D state too (docs/two-dimensions.md): N and the density then optional.
  {
    const RunConfig c =
        parse_config("[system]\ndimension = 2\ninit_file = \"s.xyz\"\n[[stage]]\ncollisions = 10\n",
                     {}, "run.toml");
    EXPECT_EQ(c.system.dimension, 2);
    EXPECT_TRUE(c.system.init_file.has_value());
    EXPECT_FALSE(c.system.N.has_value());
  }
  expect_error(
      "[system]\ndimension = 2\ninit_file = \"s.xyz\"\ndensity = 0.5\nbox = 4\n"
      "[[stage]]\ncollisions = 10\n",
      {"more than one of system.density"});
  // And the 2-D key in a 3-D run.
  expect_error(replace(kMinimal, "density = 0.25", "area_fraction = 0.3"),
               {"system.area_fraction = 0.3", "2-D", "dimension = 2"});
}

TEST(IoConfigDisksErrors, DensityRange) {
  expect_error(replace(kDisks, "area_fraction = 0.4", "area_fraction = 0.9"),
               {"system.area_fraction = 0.9", "(0, 0.8]"});
  expect_error(replace(kDisks, "area_fraction = 0.4", "density = 1.2"),
               {"system.density = 1.2", "area fraction"});
  expect_error(replace(kDisks, "area_fraction = 0.4", "box = 10"), {"system.box = 10", "N / L^2"});
  expect_error(replace(kDisks, "area_fraction = 0.4", "area_fraction = 0.4\ndensity = 0.5"),
               {"more than one of system.density"});
  expect_error(replace(kDisks, "area_fraction = 0.4", ""), {"none of system.density"});
}

}  // namespace
}  // namespace granshear::io

namespace granshear::io {
namespace {
TEST(IoConfigDisks, H5mdOffByDefaultIn2D) {
  EXPECT_FALSE(parse_config(kDisks).output.h5md);
  EXPECT_TRUE(parse_config(kDisks + "[output]\nh5md = true\n").output.h5md);
  EXPECT_FALSE(parse_config(kDisks + "[output]\nh5md = false\n").output.h5md);
}
}  // namespace
}  // namespace granshear::io
