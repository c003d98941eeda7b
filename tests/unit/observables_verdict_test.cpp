// The stability verdict on synthetic stable and unstable series.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "observables/verdict.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
using obs::testing::complex_ou;

namespace {

constexpr std::size_t kSamples = 4000;

// |A| of a complex OU with rms amplitude `rms` and correlation time 20 samples: the Rayleigh-
// distributed amplitude of a damped, noise-driven mode.
std::vector<double> noisy_amplitude(double rms, std::uint64_t seed) {
  const auto a = complex_ou(kSamples, 0.05, 0.0, 1.0, rms * rms, seed);
  std::vector<double> out;
  for (const auto& x : a) out.push_back(std::abs(x));
  return out;
}

// Steady temperature with relative fluctuations rel (real part of an OU, correlation 20 samples).
std::vector<double> steady_T(double T0, double rel, std::uint64_t seed) {
  const auto a = complex_ou(kSamples, 0.05, 0.0, 1.0, 2 * rel * rel, seed);
  std::vector<double> out;
  for (const auto& x : a) out.push_back(T0 * (1 + x.real()));
  return out;
}

// The study's unstable run, schematically: for the first 20 % of the window structure grows
// exponentially from the floor, then u_x (in thermal units) cycles between 0.6 and 1.8, the
// density mode between 0.15 and 0.45 (9 - 26 floors at N = 13500) and T by +-25 % with the cycle.
struct Unstable {
  std::vector<double> T, ux, n, Tm;
};
Unstable unstable_series(std::size_t N, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0, 1);
  Unstable u;
  const double floor = 2 / std::sqrt(double(N));
  const std::size_t grow = kSamples / 5;
  const double period = 600;
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double c = std::sin(2 * std::numbers::pi * i / period);
    if (i < grow) {
      const double f = std::exp(std::log(1.2 / floor) * i / grow);  // floor -> 1.2 sqrt(T)
      u.ux.push_back(floor * f * (1 + 0.1 * G(rng)));
      u.n.push_back(floor * std::pow(f, 0.8) * (1 + 0.1 * G(rng)));
      u.T.push_back(1 + 0.01 * G(rng));
    } else {
      u.ux.push_back((1.2 + 0.6 * c) * (1 + 0.05 * G(rng)));
      u.n.push_back((0.3 + 0.15 * c) * (1 + 0.05 * G(rng)));
      u.T.push_back(1.3 * (1 + 0.25 * c) * (1 + 0.01 * G(rng)));
    }
    u.Tm.push_back(floor * std::abs(1 + G(rng)));
  }
  return u;
}

}  // namespace

// N = 13500, linearly stable but sheared: u_x amplified to 0.25 sqrt(T) rms (15 floors, the
// Navier-Stokes estimate for the study's alpha = 0.9 run), density mode at 1.5 floors, T steady
// to 1.5 %. Expected flow fraction above 0.5: Rayleigh tail exp(-(0.5/0.25)^2) = 1.8 %; with
// 4000 samples correlated over ~20 (about 200 independent), its std is ~1 %: checked below 5 %.
TEST(ObservablesVerdict, AmplifiedNoiseIsStable) {
  const std::size_t N = 13500;
  const double floor = 2 / std::sqrt(double(N));
  const auto T = steady_T(0.9, 0.015, 1);
  const auto ux = noisy_amplitude(0.25, 2);
  const auto dn = noisy_amplitude(1.5 * floor, 3);
  const auto tm = noisy_amplitude(std::sqrt(2.0 / 3.0) * floor, 4);
  const auto v = obs::stability_verdict({N, T, ux, dn, tm});
  EXPECT_FALSE(v.unstable) << v.reason;
  EXPECT_STREQ(v.verdict(), "stable");
  EXPECT_FALSE(v.flow_structure);
  EXPECT_LT(v.ux_fraction_above, 0.05);
  EXPECT_NEAR(v.ux_rms, 0.25, 0.05);
  EXPECT_GT(v.ux_rms, 10 * v.ux_floor);  // far above the floor, and still stable
  EXPECT_FALSE(v.density_structure);
  EXPECT_FALSE(v.temperature_structure);
  EXPECT_FALSE(v.unsteady_T);
  EXPECT_NEAR(v.T_mean, 0.9, 0.01);
  EXPECT_NEAR(v.T_relative_std_bound, 0.05, 1e-15);
  EXPECT_NEAR(v.density_floor, floor, 1e-15);
  EXPECT_NEAR(v.density_threshold, 10 * floor, 1e-15);
  EXPECT_NEAR(v.temperature_floor, 2 * std::sqrt(2.0 / 3.0) / std::sqrt(double(N)), 1e-15);
  EXPECT_EQ(v.T_samples, kSamples);
}

// N = 500: floors are 0.089, the temperature fluctuates by 6 % (bound 5 sqrt(2/1500) = 0.18),
// u_x amplified to 0.25: stable.
TEST(ObservablesVerdict, SmallSystemStable) {
  const std::size_t N = 500;
  const double floor = 2 / std::sqrt(double(N));
  const auto v = obs::stability_verdict({N, steady_T(0.95, 0.06, 5), noisy_amplitude(0.25, 6),
                                         noisy_amplitude(floor, 7), noisy_amplitude(floor, 8)});
  EXPECT_FALSE(v.unstable) << v.reason;
  EXPECT_NEAR(v.T_relative_std_bound, 5 * std::sqrt(2.0 / 1500), 1e-12);
  EXPECT_FALSE(v.unsteady_T);
}

// The schematic unstable run: every criterion fires.
TEST(ObservablesVerdict, GrowingCyclingStructureIsUnstable) {
  const std::size_t N = 13500;
  const auto u = unstable_series(N, 9);
  const auto v = obs::stability_verdict({N, u.T, u.ux, u.n, u.Tm});
  EXPECT_TRUE(v.unstable) << v.reason;
  EXPECT_STREQ(v.verdict(), "unstable");
  EXPECT_TRUE(v.flow_structure);
  EXPECT_GT(v.ux_fraction_above, 0.5);
  EXPECT_TRUE(v.density_structure);
  EXPECT_TRUE(v.unsteady_T);
  EXPECT_FALSE(v.temperature_structure);  // planted at the floor
  EXPECT_GT(v.ux_max, 1.5);
  EXPECT_NE(v.reason.find("unstable"), std::string::npos);
}

// Structure in u_x alone (steady 0.8 sqrt(T), no density or temperature signature, steady T) is
// not called unstable: the linear instability lives in the density / temperature branch.
TEST(ObservablesVerdict, FlowStructureAloneIsStable) {
  const std::size_t N = 13500;
  const double floor = 2 / std::sqrt(double(N));
  const auto v = obs::stability_verdict({N, steady_T(1.0, 0.01, 10), noisy_amplitude(0.8, 11),
                                         noisy_amplitude(floor, 12), noisy_amplitude(floor, 13)});
  EXPECT_TRUE(v.flow_structure);
  EXPECT_FALSE(v.unstable) << v.reason;
}

// Density structure and unsteady T without the flow structure: stable by the rule (reported so).
TEST(ObservablesVerdict, CoupledBranchAloneIsStable) {
  const std::size_t N = 13500;
  const double floor = 2 / std::sqrt(double(N));
  const auto v = obs::stability_verdict(
      {N, steady_T(1.0, 0.2, 14), noisy_amplitude(0.2, 15), noisy_amplitude(20 * floor, 16), {}});
  EXPECT_TRUE(v.density_structure);
  EXPECT_TRUE(v.unsteady_T);
  EXPECT_FALSE(v.flow_structure);
  EXPECT_FALSE(v.unstable);
  EXPECT_EQ(v.temperature_samples, 0u);
}

// Each alternative of the coupled criterion suffices together with the flow structure.
TEST(ObservablesVerdict, EachCoupledCriterionSuffices) {
  const std::size_t N = 13500;
  const double floor = 2 / std::sqrt(double(N));
  const auto ux = noisy_amplitude(1.0, 17);
  const auto Tsteady = steady_T(1.0, 0.01, 18);
  const auto quiet = noisy_amplitude(floor, 19);
  EXPECT_TRUE(obs::stability_verdict({N, steady_T(1.0, 0.1, 20), ux, quiet, quiet}).unstable);
  EXPECT_TRUE(
      obs::stability_verdict({N, Tsteady, ux, noisy_amplitude(20 * floor, 21), quiet}).unstable);
  EXPECT_TRUE(
      obs::stability_verdict({N, Tsteady, ux, quiet, noisy_amplitude(20 * floor, 22)}).unstable);
  EXPECT_FALSE(obs::stability_verdict({N, Tsteady, ux, quiet, quiet}).unstable);
}

TEST(ObservablesVerdict, DegenerateInputs) {
  EXPECT_THROW(obs::stability_verdict({0, {}, {}, {}, {}}), std::invalid_argument);
  const auto v = obs::stability_verdict({100, {}, {}, {}, {}});
  EXPECT_FALSE(v.unstable);
  const auto text = obs::stability_rule_text();
  EXPECT_NE(text.find("0.5 sqrt(T)"), std::string_view::npos);
  EXPECT_NE(text.find("10 times"), std::string_view::npos);
}

// Issue 15: a borderline fraction reads unambiguously -- the counts and the count needed, not a
// percentage rounded to the threshold ("10.0% of samples, need 10%").
TEST(ObservablesVerdict, ReasonPrintsTheUnroundedComparison) {
  const std::size_t N = 13500;
  // 1000 samples, 99 of them above 0.5: 9.9 %, just short of 10 %.
  std::vector<double> ux(1000, 0.1);
  for (std::size_t i = 0; i < 99; ++i) ux[i * 10] = 0.9;
  const std::vector<double> T(1000, 1.0);
  const auto v = obs::stability_verdict({N, T, ux, {}, {}});
  EXPECT_FALSE(v.flow_structure);
  EXPECT_NE(v.reason.find("flow no (|ux|/sqrt(T) > 0.5 in 99 of 1000 samples = 9.9%, need >= "
                          "10% = 100 samples)"),
            std::string::npos)
      << v.reason;
  ux[5] = 0.9;  // the 100th: exactly the threshold, which counts
  const auto w = obs::stability_verdict({N, T, ux, {}, {}});
  EXPECT_TRUE(w.flow_structure);
  EXPECT_NE(w.reason.find("in 100 of 1000 samples = 10%"), std::string::npos) << w.reason;
  EXPECT_NE(w.reason.find("T rel. std 0 <= bound 0.05 (steady)"), std::string::npos) << w.reason;
}
