// The mixture keys of the configuration (docs/mixtures.md, docs/configuration.md): [system]
// model = "mixture", [[species]] or [system.diameter_distribution], packing_fraction,
// growth_rate; defaults, the effective configuration read back equal, the grains it gives, and
// every bad value refused with the key, the value and what is allowed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/config.hpp"

namespace granshear::io {
namespace {

const std::string kBinary = R"(
[system]
N = 1001
model = "mixture"
packing_fraction = 0.3

[[species]]
diameter = 1.0
fraction = 0.5

[[species]]
diameter = 0.5
mass = 0.2
fraction = 0.5

[[stage]]
collisions = 1000
)";

const std::string kUniform = R"(
[system]
N = 400
model = "mixture"
density = 0.5

[system.diameter_distribution]
kind = "uniform"
min = 0.8
max = 1.2

[[stage]]
collisions = 1000
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

void expect_error(const std::string& toml, const std::vector<std::string>& parts) {
  try {
    parse_config(toml, {}, "run.toml");
    ADD_FAILURE() << "expected a ConfigError containing '" << parts.front() << "'";
  } catch (const ConfigError& e) {
    for (const auto& p : parts) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << p;
    }
  }
}

TEST(IoConfigMixture, SpeciesDefaultsGrainsAndRoundTrip) {
  const RunConfig c = parse_config(kBinary);
  ASSERT_TRUE(c.system.mixture());
  ASSERT_EQ(c.system.species.size(), 2u);
  EXPECT_EQ(c.system.species[0].mass_value(), 1.0);  // diameter^3 by default
  EXPECT_EQ(c.system.species[1].mass_value(), 0.2);
  EXPECT_EQ(c.system.growth_rate, 0.05);
  EXPECT_EQ(*c.system.packing_fraction, 0.3);
  EXPECT_EQ(parse_config(to_toml(c)), c) << to_toml(c);
  // N = 1001 at fractions 1/2: the largest remainder decides, and the total is N.
  const MixtureGrains g = mixture_grains(c.system);
  ASSERT_EQ(g.diameter.size(), 1001u);
  EXPECT_EQ(std::count(g.species.begin(), g.species.end(), 0) +
                std::count(g.species.begin(), g.species.end(), 1),
            1001);
  EXPECT_LE(std::abs(std::count(g.species.begin(), g.species.end(), 0) - 500), 1);
  for (std::size_t i = 0; i < g.diameter.size(); ++i) {
    EXPECT_EQ(g.mass[i], g.species[i] == 0 ? 1.0 : 0.2);
  }
  EXPECT_DOUBLE_EQ(mixture_mean_cube(c.system), 0.5 * 1.0 + 0.5 * 0.125);
}

TEST(IoConfigMixture, DistributionGrainsAndRoundTrip) {
  const RunConfig c = parse_config(kUniform);
  ASSERT_TRUE(c.system.diameter_distribution);
  EXPECT_EQ(parse_config(to_toml(c)), c) << to_toml(c);
  const MixtureGrains g = mixture_grains(c.system);
  ASSERT_EQ(g.diameter.size(), 400u);
  double mean = 0;
  for (std::size_t i = 0; i < g.diameter.size(); ++i) {
    EXPECT_GE(g.diameter[i], 0.8);
    EXPECT_LE(g.diameter[i], 1.2);
    EXPECT_DOUBLE_EQ(g.mass[i], std::pow(g.diameter[i], 3));
    EXPECT_EQ(g.species[i], -1);
    mean += g.diameter[i] / 400;
  }
  EXPECT_NEAR(mean, 1.0, 0.03);  // 4 standard errors of the mean: 0.4 / sqrt(12 * 400)
  const RunConfig l = parse_config(
      replace(replace(kUniform, "kind = \"uniform\"", "kind = \"lognormal\""),
              "min = 0.8\nmax = 1.2", "median = 1.0\nlog_sd = 0.2\nmass_exponent = 2"));
  EXPECT_EQ(parse_config(to_toml(l)), l) << to_toml(l);
  const MixtureGrains lg = mixture_grains(l.system);
  for (std::size_t i = 0; i < lg.diameter.size(); ++i) {
    EXPECT_GE(lg.diameter[i], std::exp(-0.6) * (1 - 1e-12));
    EXPECT_LE(lg.diameter[i], std::exp(0.6) * (1 + 1e-12));
    EXPECT_DOUBLE_EQ(lg.mass[i], lg.diameter[i] * lg.diameter[i]);
  }
  // <d^3> of the truncated lognormal: close to exp(4.5 s^2) for s = 0.2 (the 3-sigma
  // truncation removes ~0.3 % of the weight).
  EXPECT_NEAR(mixture_mean_cube(l.system), std::exp(4.5 * 0.04), 0.01);
}

TEST(IoConfigMixture, BadValuesAreRefused) {
  expect_error(replace(kBinary, "diameter = 0.5", "diameter = -0.5"),
               {"species[1].diameter = -0.5 is out of range: must be > 0"});
  expect_error(replace(kBinary, "mass = 0.2", "mass = 0"),
               {"species[1].mass = 0 is out of range: must be > 0"});
  expect_error(replace(kBinary, "mass = 0.2\nfraction = 0.5", "mass = 0.2\nfraction = 0.4"),
               {"the species fractions sum to 0.9; they must sum to 1"});
  expect_error(replace(kBinary, "mass = 0.2", "mass = 0.2\nradius = 1"), {"species[1]", "radius"});
  expect_error(replace(kBinary, "packing_fraction = 0.3", "packing_fraction = 0.66"),
               {"system.packing_fraction = 0.66 is out of range",
                "which the Lubachevsky-Stillinger growth cannot reach", "(0, 0.6]"});
  // <d^3> = 1.04 for d uniform in [0.8, 1.2]: n = 1.2 is packing fraction 0.653.
  expect_error(replace(kUniform, "density = 0.5", "density = 1.2"),
               {"system.density = 1.2 is out of range: gives the packing fraction 0.65"});
  expect_error(replace(kUniform, "density = 0.5", "density = 0.5\npacking_fraction = 0.2"),
               {"system.packing_fraction and system.density are both given"});
  expect_error(replace(kUniform, "max = 1.2", "max = 0.7"),
               {"system.diameter_distribution.max = 0.7 is out of range: must be > min = 0.8"});
  expect_error(replace(kUniform, "kind = \"uniform\"", "kind = \"gaussian\""),
               {"system.diameter_distribution.kind = 'gaussian' is not a distribution: allowed "
                "values: uniform, lognormal"});
  expect_error(replace(kUniform, "max = 1.2", "max = 1.2\nlog_sd = 0.1"),
               {"system.diameter_distribution.log_sd = 0.1 is not a parameter of kind = "
                "'uniform'"});
  expect_error(replace(kUniform, "max = 1.2", "max = 1.2\nwidth = 1"),
               {"system.diameter_distribution", "width"});
  expect_error(
      replace(replace(kBinary, "model = \"mixture\"\npacking_fraction = 0.3", "density = 0.3"),
              "N = 1001", "N = 500"),
      {"[[species]] tables describe a mixture, but system.model = 'smooth'"});
  expect_error(replace(kBinary, "model = \"mixture\"\n", ""), {"packing_fraction"});
  expect_error(
      replace(kBinary, "collisions = 1000", "collisions = 1000\nshear_rate = \"energy-balance\""),
      {"stage[0].shear_rate = 'energy-balance' is not allowed with system.model = "
       "'mixture'"});
  expect_error(
      replace(kBinary, "packing_fraction = 0.3", "packing_fraction = 0.3\ngrowth_rate = 0"),
      {"system.growth_rate = 0 is out of range: must be in (0, 1]"});
  expect_error(replace(kBinary, "fraction = 0.5\n\n[[stage]]",
                       "fraction = 0.5\n\n[system.diameter_distribution]\nkind = \"uniform\"\nmin "
                       "= 1\nmax = 2\n\n[[stage]]"),
               {"both [[species]] and system.diameter_distribution are given"});
}

// init_file for mixtures: the grains come from the file (read by the run); the configuration
// accepts it alone and refuses the keys that would give the grains or the box another way.
TEST(IoConfigMixture, InitFileGivesTheGrains) {
  const std::string text = R"(
[system]
model = "mixture"
init_file = "state.xyz"

[[stage]]
collisions = 10
)";
  const RunConfig c = parse_config(text, {}, "run.toml");
  EXPECT_TRUE(c.system.mixture());
  ASSERT_TRUE(c.system.init_file);
  EXPECT_TRUE(c.system.species.empty());
  // The effective configuration (with N and box, as the run writes it) reads back equal.
  RunConfig resolved = c;
  resolved.system.N = 500;
  resolved.system.box = 9.5;
  EXPECT_EQ(parse_config(to_toml(resolved), {}, "config.toml"), resolved);
  expect_error(text + "\n[[species]]\ndiameter = 1.0\nfraction = 1.0\n",
               {"[[species]] tables and system.init_file are both given"});
  expect_error(replace(text, "init_file = \"state.xyz\"",
                       "init_file = \"state.xyz\"\npacking_fraction = 0.3"),
               {"system.packing_fraction", "is not used with system.init_file"});
  expect_error(
      replace(text, "init_file = \"state.xyz\"", "init_file = \"state.xyz\"\nlattice = \"fcc\""),
      {"system.lattice"});
}

}  // namespace
}  // namespace granshear::io
