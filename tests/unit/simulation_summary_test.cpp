// summary.json's steadiness judgement and warnings (issue 15, points 3 and 4).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "simulation/summary.hpp"

namespace sim = granshear::simulation;
using json = nlohmann::ordered_json;

namespace {

constexpr std::size_t kN = 13500;

struct Series {
  std::vector<double> T, ux, n, Tm;
};

// A steady uniform shear: T fluctuates by 1 %, modes at their noise floors.
Series steady(std::size_t samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const double floor = 2 / std::sqrt(double(kN));
  Series s;
  for (std::size_t i = 0; i < samples; ++i) {
    s.T.push_back(1 + 0.01 * g(rng));
    s.ux.push_back(std::abs(floor * (1 + 0.3 * g(rng))));
    s.n.push_back(std::abs(floor * (1 + 0.3 * g(rng))));
    s.Tm.push_back(std::abs(floor * (1 + 0.3 * g(rng))));
  }
  return s;
}

bool any_contains(const std::vector<std::string>& v, const std::string& what) {
  for (const auto& s : v) {
    if (s.find(what) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST(SimulationSummary, SteadyShearIsSteady) {
  const Series s = steady(800, 1);
  const sim::Steadiness st = sim::judge_steadiness(kN, s.T, s.ux, s.n, s.Tm);
  EXPECT_TRUE(st.steady);
  EXPECT_TRUE(st.reasons.empty()) << st.reasons.front();
}

// The demo's production: T climbs from 0.77 to 2.55, u_x grows to ~100 noise floors.
TEST(SimulationSummary, HeatingRunWithFlowStructureIsNotSteady) {
  Series s = steady(800, 2);
  const double floor = 2 / std::sqrt(double(kN));
  for (std::size_t i = 0; i < s.T.size(); ++i) {
    const double f = double(i) / (s.T.size() - 1);
    s.T[i] *= 0.77 + (2.55 - 0.77) * f;
    s.ux[i] = floor * std::exp(std::log(106.0) * f);  // thermal units
  }
  const sim::Steadiness st = sim::judge_steadiness(kN, s.T, s.ux, s.n, s.Tm);
  EXPECT_FALSE(st.steady);
  EXPECT_TRUE(any_contains(st.reasons, "T fluctuates: relative std over the window"));
  EXPECT_TRUE(any_contains(st.reasons, "T drifts: T = "));
  EXPECT_TRUE(any_contains(st.reasons, "the flow is not uniform: |u_x(k1)|/sqrt(T) > 0.5 in "));
  EXPECT_TRUE(any_contains(st.reasons, "= 106 noise floors")) << st.reasons.back();
  EXPECT_FALSE(any_contains(st.reasons, "density structure"));
}

// A slow drift well inside the fluctuation bound is still caught by the halves test.
TEST(SimulationSummary, DriftAloneIsNotSteady) {
  Series s = steady(2000, 3);
  for (std::size_t i = 0; i < s.T.size(); ++i) s.T[i] *= 1 + 0.04 * double(i) / s.T.size();
  const sim::Steadiness st = sim::judge_steadiness(kN, s.T, s.ux, s.n, s.Tm);
  EXPECT_FALSE(st.steady);
  ASSERT_EQ(st.reasons.size(), 1u);
  EXPECT_NE(st.reasons[0].find("T drifts"), std::string::npos) << st.reasons[0];
}

TEST(SimulationSummary, TooFewSamplesAreNotJudgedSteady) {
  const Series s = steady(sim::kSteadyMinSamples - 1, 4);
  const sim::Steadiness st = sim::judge_steadiness(kN, s.T, s.ux, s.n, s.Tm);
  EXPECT_FALSE(st.steady);
  ASSERT_EQ(st.reasons.size(), 1u);
  EXPECT_NE(st.reasons[0].find("too few samples to judge: 15"), std::string::npos);
}

// The bound on T's relative fluctuation counts d degrees of freedom per grain: with N = 100 a
// relative std of 0.45 is above the spheres' bound 5 sqrt(2 / (3 N)) = 0.41 and below the
// disks' 5 sqrt(2 / (2 N)) = 0.5.
TEST(SimulationSummary, TemperatureBoundUsesTheDimension) {
  const std::size_t n = 100;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Series s = steady(4000, 5);
  for (double& t : s.T) t = 1 + 0.45 * std::sqrt(3.0) * u(rng);  // relative std 0.45
  const sim::Steadiness spheres = sim::judge_steadiness(n, s.T, s.ux, s.n, s.Tm, 3);
  const sim::Steadiness disks = sim::judge_steadiness(n, s.T, s.ux, s.n, s.Tm, 2);
  EXPECT_TRUE(any_contains(spheres.reasons, "(max(0.05, 5 sqrt(2/(3N))))"));
  EXPECT_FALSE(any_contains(disks.reasons, "T fluctuates")) << disks.reasons.front();
}

TEST(SimulationSummary, StageOrdersRoundTripThroughTheCheckpointText) {
  std::vector<sim::StageOrder> orders(2);
  orders[0].stage = 0;
  orders[0].collisions = 5000000;
  orders[0].order.N = 500;
  orders[0].order.cells = 5;
  orders[0].order.amplitude = 0.9612345678901234;
  for (int k = 0; k < 4; ++k) orders[0].order.amplitudes[k] = 0.9 + 0.01 * k;
  orders[0].order.fluid_level = 1 / std::sqrt(500.0);
  orders[0].order.threshold = 0.3;
  orders[0].order.crystalline = true;
  orders[1] = orders[0];
  orders[1].stage = 1;
  orders[1].order.crystalline = false;
  const auto back = sim::parse_stage_orders(sim::serialize_stage_orders(orders));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].collisions, 5000000u);
  EXPECT_EQ(back[0].order.amplitude, orders[0].order.amplitude);  // bit-exact
  EXPECT_EQ(back[0].order.amplitudes[3], orders[0].order.amplitudes[3]);
  EXPECT_EQ(back[0].order.fluid_level, orders[0].order.fluid_level);
  EXPECT_TRUE(back[0].order.crystalline);
  EXPECT_EQ(back[1].stage, 1u);
  EXPECT_FALSE(back[1].order.crystalline);
  EXPECT_TRUE(sim::parse_stage_orders("[]").empty());
}

TEST(SimulationSummary, WarningsForAnUnsteadyShearAndAFrozenLattice) {
  json summary;
  summary["density"] = 1.2;
  json melt;
  melt["name"] = "melt";
  melt["shear_rate"] = 0.0;
  melt["steady"] = true;
  melt["reasons"] = json::array();
  melt["order_parameter"] = {
      {"amplitude", 0.96}, {"threshold", 0.3}, {"fluid_level", 0.0447}, {"crystalline", true}};
  json prod;
  prod["name"] = "production";
  prod["shear_rate"] = 0.5;
  prod["steady"] = false;
  prod["reasons"] = {"T drifts: T = 0.9 and 2.1", "the flow is not uniform"};
  prod["order_parameter"] = {
      {"amplitude", 0.01}, {"threshold", 0.3}, {"fluid_level", 0.0447}, {"crystalline", false}};
  summary["stages"] = {melt, prod};

  const auto w0 = sim::stage_warnings(summary, 0);
  ASSERT_EQ(w0.size(), 1u);
  EXPECT_NE(w0[0].find("stage 0 'melt' ended as a crystal: FCC Bragg amplitude 0.96 > 0.3"),
            std::string::npos)
      << w0[0];
  EXPECT_NE(w0[0].find("did not melt"), std::string::npos);
  EXPECT_NE(w0[0].find("freezing density n = 0.9435"), std::string::npos) << w0[0];

  const auto w1 = sim::stage_warnings(summary, 1);
  ASSERT_EQ(w1.size(), 1u);
  EXPECT_NE(w1[0].find("stage 1 'production' is not a steady uniform shear: T drifts: T = 0.9 "
                       "and 2.1; the flow is not uniform."),
            std::string::npos)
      << w1[0];
  EXPECT_NE(w1[0].find("\"rheology_valid\": false"), std::string::npos);
  EXPECT_TRUE(sim::stage_warnings(summary, 2).empty());

  summary["density"] = 0.25;  // below freezing: no phase remark, a hint instead
  const auto w2 = sim::stage_warnings(summary, 0);
  ASSERT_EQ(w2.size(), 1u);
  EXPECT_NE(w2[0].find("lengthen the melting stage"), std::string::npos) << w2[0];
}

TEST(SimulationSummary, DamagedStageOrdersAreReportedByName) {
  for (const char* bad : {"{", "[{\"stage\": 0}]", "[{\"stage\": \"x\"}]"}) {
    try {
      sim::parse_stage_orders(bad);
      ADD_FAILURE() << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("'stage_orders'"), std::string::npos) << e.what();
    }
  }
}
