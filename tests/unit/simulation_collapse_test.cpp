// Inelastic-collapse detection (simulation/collapse_detector.hpp): synthetic windows for each
// criterion, then the real engine: a dense, strongly inelastic cooling gas collapses without the
// TC model (detected, the grains named, a tc suggested) and runs with the suggested tc.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "engine/event_engine.hpp"
#include "observables/temperature.hpp"
#include "rules/constant_alpha.hpp"
#include "rules/tc_model.hpp"
#include "simulation/collapse_detector.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear::simulation {
namespace {

constexpr std::size_t kN = 500;
constexpr double kDensity = 0.5;

// Per-grain counts after `collisions` collisions spread evenly at random over all grains.
std::vector<std::uint32_t> spread(std::vector<std::uint32_t> c, std::uint64_t collisions,
                                  std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, c.size() - 1);
  for (std::uint64_t k = 0; k < collisions; ++k) {
    const std::size_t i = pick(rng);
    std::size_t j = pick(rng);
    while (j == i) j = pick(rng);
    ++c[i];
    ++c[j];
  }
  return c;
}

double expected_time(std::uint64_t collisions, double T) {
  return 2.0 * collisions / (kN * enskog_collision_frequency(kDensity, T));
}

TEST(CollapseDetector, EnskogFrequencyMatchesTheElasticGas) {
  // n = 0.5, T = 1: chi = 2.160, omega = 4 sqrt(pi) n chi = 7.657 (the engine measures 7.5-7.7).
  EXPECT_NEAR(enskog_collision_frequency(0.5, 1.0), 7.657, 0.002);
  EXPECT_NEAR(enskog_collision_frequency(0.5, 4.0), 2 * 7.657, 0.004);
}

TEST(CollapseDetector, WindowLength) {
  EXPECT_EQ(CollapseDetector(100, 0.5).window(), kCollapseMinWindow);
  EXPECT_EQ(CollapseDetector(13500, 0.25).window(), 20 * 13500u);
  CollapseDetector d(kN, kDensity);
  EXPECT_FALSE(d.due(1u << 30));  // not started
  d.start(1000, 0, std::vector<std::uint32_t>(kN, 0), 1);
  EXPECT_FALSE(d.due(1000 + d.window() - 1));
  EXPECT_TRUE(d.due(1000 + d.window()));
}

TEST(CollapseDetector, HealthyGasIsNotFlagged) {
  std::mt19937_64 rng(1);
  CollapseDetector d(kN, kDensity);
  std::vector<std::uint32_t> c(kN, 0);
  d.start(0, 0, c, 1.0);
  const std::uint64_t w = d.window();
  // Even a gas colliding 100 times faster than the homogeneous rate is healthy.
  c = spread(c, w, rng);
  EXPECT_FALSE(d.check(w, 0.01 * expected_time(w, 1.0), c, 1.0, 0.0));
}

TEST(CollapseDetector, FrozenClockWithSpreadCollisionsIsNotFlagged) {
  // Criterion 2 alone protects against a wrong time estimate: many grains, no collapse.
  std::mt19937_64 rng(2);
  CollapseDetector d(kN, kDensity);
  std::vector<std::uint32_t> c(kN, 0);
  d.start(0, 5.0, c, 1.0);
  c = spread(c, d.window(), rng);
  EXPECT_FALSE(d.check(d.window(), 5.0, c, 1.0, 0.0));
}

TEST(CollapseDetector, FewGrainsWithTimeAdvancingAreNotFlagged) {
  CollapseDetector d(kN, kDensity);
  std::vector<std::uint32_t> c(kN, 7);
  d.start(0, 0, c, 1.0);
  const std::uint64_t w = d.window();
  c[10] += w;
  c[11] += w;
  EXPECT_FALSE(d.check(w, expected_time(w, 1.0), c, 1.0, 0.0));
}

TEST(CollapseDetector, CollapseIsReportedWithItsGrains) {
  CollapseDetector d(kN, kDensity);
  // Counters near the 32-bit wrap: the per-window differences must still be right.
  std::vector<std::uint32_t> c(kN, 0xFFFFFFF0u);
  d.start(50000, 3.0, c, 0.5);
  const std::uint64_t w = d.window();
  // Grain 42 in every collision, alternately with 7 and 99 (a three-grain chain), a few others.
  for (std::uint64_t k = 0; k < w; ++k) {
    c[42] += 1;
    c[k % 2 ? 7 : 99] += 1;
  }
  c[1] += 3;
  c[2] += 3;
  const auto r = d.check(50000 + w, 3.0 + 1e-12, c, 0.4, 0.0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->window_collisions, w);
  EXPECT_EQ(r->temperature, 0.5);  // the larger of the two ends
  EXPECT_EQ(r->grain_count, 3u);
  ASSERT_EQ(r->grains.size(), 3u);
  EXPECT_EQ(r->grains[0].id, 42u);
  EXPECT_EQ(r->grains[0].collisions, w);
  EXPECT_EQ(r->grains[1].id, 7u);
  EXPECT_EQ(r->grains[2].id, 99u);
  EXPECT_GT(r->share, 0.99);
  const double tau = 1 / enskog_collision_frequency(kDensity, 0.5);
  EXPECT_NEAR(r->mean_free_time, tau, 1e-12);
  EXPECT_NEAR(r->suggested_tc, kSuggestedTcFraction * tau, 0.5 * kSuggestedTcFraction * tau);

  const std::string m = collapse_message(*r, "cooling", 1, 0.0, "Saved.");
  for (const char* part :
       {"inelastic collapse", "stage 'cooling'", "grain 42", "grain 7", "grain 99", "TC model",
        "tc = 2e-4", "--set stage.cooling.tc=2e-4", "Saved."}) {
    EXPECT_NE(m.find(part), std::string::npos) << part << "\n" << m;
  }
  // A stage that already used the TC model is told to raise tc; odd names go by index.
  const std::string m2 = collapse_message(*r, "my stage", 2, 1e-3, "");
  EXPECT_NE(m2.find("did not prevent it: increase tc to 1e-2"), std::string::npos) << m2;
  EXPECT_NE(m2.find("--set stage.2.tc=1e-2"), std::string::npos) << m2;
  // The next window starts where this one ended.
  EXPECT_FALSE(d.due(50000 + w + 1));
}

// --- the real engine ----------------------------------------------------------------------

template <class Rule>
std::optional<CollapseReport> run_watched(const SystemState& s0, const Rule& rule,
                                          std::uint64_t collisions, double* time_reached) {
  EventEngine<Rule> e(s0, rule);
  CollapseDetector d(e.size(), kDensity);
  auto temperature = [&] { return observables::kinetic_temperature(e.snapshot()).T; };
  d.start(e.collisions(), e.time(), collision_counts(e), temperature());
  const std::uint64_t end = e.collisions() + collisions;
  while (e.collisions() < end) {
    e.run(std::min(end, e.collisions() + 10000));
    if (!d.due(e.collisions())) continue;
    if (auto r = d.check(e.collisions(), e.time(), collision_counts(e), temperature(), 0.0)) {
      return r;
    }
  }
  *time_reached = e.time();
  return std::nullopt;
}

TEST(CollapseDetector, DenseInelasticGasCollapsesWithoutTcAndNotWithIt) {
  // N = 500, n = 0.5, melted elastically, then alpha = 0.1: collapses within ~2e4 collisions.
  const SystemState s0 = testing::melted_fluid(kN, kDensity, 0.0, 3, 200);
  double t = 0;
  const auto r = run_watched(s0, ConstantAlpha{0.1}, 200000, &t);
  ASSERT_TRUE(r) << "no collapse detected";
  EXPECT_LT(r->window_time, kCollapseTimeFraction * r->expected_time);
  EXPECT_LE(r->grain_count, kCollapseMinGrains);
  EXPECT_LT(r->collisions, s0.collisions + 100000);
  ASSERT_GT(r->suggested_tc, 0);
  // With the suggested tc the same gas keeps its clock running.
  const auto r2 = run_watched(s0, TCModel{0.1, r->suggested_tc}, 200000, &t);
  EXPECT_FALSE(r2) << collapse_message(*r2, "cooling", 0, r->suggested_tc, "");
  EXPECT_GT(t, s0.time + 1.0);
}

}  // namespace
}  // namespace granshear::simulation
