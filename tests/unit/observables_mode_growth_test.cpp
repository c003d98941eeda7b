// Departure from the noise floor and the exponential growth-rate fit.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "observables/mode_growth.hpp"

namespace obs = granshear::observables;

namespace {

struct Series {
  std::vector<double> t, amp;
};

// |s(t) e^{i theta} (1 + mult xi) + noise|: s(t) = A0 exp(rate t) capped at cap, complex Gaussian
// noise with rms `floor` (each component floor / sqrt 2), multiplicative noise `mult`.
Series growing(std::size_t n, double dt, double A0, double rate, double cap, double floor,
               double mult, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0, 1);
  Series s;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i * dt;
    const double sig = std::min(A0 * std::exp(rate * t), cap) * (1 + mult * G(rng));
    const std::complex<double> a =
        std::polar(sig, 0.3 * t) + floor / std::sqrt(2.0) * std::complex<double>(G(rng), G(rng));
    s.t.push_back(t);
    s.amp.push_back(std::abs(a));
  }
  return s;
}

}  // namespace

TEST(ObservablesModeGrowth, ExactExponential) {
  std::vector<double> t, a;
  for (int i = 0; i < 20; ++i) {
    t.push_back(0.5 * i);
    a.push_back(2.0 * std::exp(-0.3 * 0.5 * i));
  }
  const auto g = obs::fit_exponential(t, a, 0, t.size());
  ASSERT_TRUE(g.ok);
  EXPECT_NEAR(g.rate, -0.3, 1e-12);
  EXPECT_NEAR(g.intercept, std::log(2.0), 1e-12);
  EXPECT_LT(g.residual_rms, 1e-12);
}

// Departure needs `sustain_samples` consecutive samples above factor * floor: a 4-sample spike is
// ignored, the later 5-sample stretch is found.
TEST(ObservablesModeGrowth, DepartureNeedsSustainedExcess) {
  std::vector<double> amp(40, 1.0);
  for (int i = 5; i < 9; ++i) amp[i] = 5.0;
  for (int i = 20; i < 25; ++i) amp[i] = 5.0;
  const std::vector<double> floor{1.0};
  const auto d = obs::first_departure(amp, floor, {3.0, 5});
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(*d, 20u);
  EXPECT_FALSE(obs::first_departure(amp, floor, {3.0, 6}).has_value());
  EXPECT_FALSE(obs::first_departure(amp, std::vector<double>{}, {}).has_value());
  const std::vector<double> t(40, 0.0), short_floor(10, 1.0);
  EXPECT_STREQ(obs::fit_growth_rate(t, amp, short_floor).reason,
               "floor must have one entry or one per sample");
}

// Synthetic growth: floor 0.01, A0 = 1e-3, rate 0.05 per unit time, cap 1, 5 % multiplicative
// noise, dt = 1. The signal crosses 3 floors at t = ln(30)/0.05 = 68 and 0.25 of its maximum at
// t ~ ln(263)/0.05 = 111: about 40 points. ln|s + n| is unbiased for circular noise below the
// signal (ln|1 + z| is harmonic for |z| < 1), so the fit is unbiased; expected slope error ~ 0.1 /
// sqrt(40^3 / 12) ~ 0.0014 (3 %). Tolerances: 4 reported errors and 10 % relative; the window
// start within 15 samples of 68.
TEST(ObservablesModeGrowth, GrowthRateOfNoisyExponential) {
  const double rate = 0.05, floor = 0.01;
  const auto s = growing(400, 1.0, 1e-3, rate, 1.0, floor, 0.05, 77);
  const auto g = obs::fit_growth_rate(s.t, s.amp, std::vector<double>{floor});
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_NEAR(g.rate, rate, 4 * g.rate_error);
  EXPECT_NEAR(g.rate, rate, 0.1 * rate);
  EXPECT_GE(g.rate_error, g.rate_error_naive);
  EXPECT_NEAR(double(g.first), 68.0, 15.0);
  EXPECT_GT(g.n_points, 25u);
  double amax = 0;
  for (std::size_t i = g.first; i < s.amp.size(); ++i) amax = std::max(amax, s.amp[i]);
  for (std::size_t i = g.first; i < g.last; ++i) EXPECT_LT(s.amp[i], 0.25 * amax);
  EXPECT_GE(s.amp[g.last], 0.25 * amax);
}

// Pure noise at the floor: no departure (P(|a| > 3 rms) = e^-9 per sample, needed 5 in a row).
TEST(ObservablesModeGrowth, PureNoiseDoesNotDepart) {
  const auto s = growing(5000, 1.0, 0.0, 0.0, 0.0, 0.02, 0.0, 79);
  const auto g = obs::fit_growth_rate(s.t, s.amp, std::vector<double>{0.02});
  EXPECT_FALSE(g.ok);
  EXPECT_STREQ(g.reason, "the amplitude never departs from the noise floor");
}

// An amplified but steady amplitude (constant 5 or 20 floors, 5 % noise): it departs at once but
// does not grow. At 5 floors the saturation level (0.25 of the maximum, ~1.45 floors) is below the
// departure level; at 20 floors the window closes at once (fewer than min_points samples).
TEST(ObservablesModeGrowth, SteadyAmplifiedLevelIsNotGrowth) {
  for (double level : {0.05, 0.2}) {
    const auto s = growing(500, 1.0, level, 0.0, 1.0, 0.01, 0.05, 81);
    const auto g = obs::fit_growth_rate(s.t, s.amp, std::vector<double>{0.01});
    EXPECT_FALSE(g.ok) << level;
    EXPECT_EQ(g.first, 0u) << level;
  }
}

// A transient rise, a plateau, then a later, slower growth (the shape of a u_x mode lifted up by
// the shear and later fed by an instability): s(t) = 3.5 e^{0.2 t} up to t = 10, constant until
// t = 50, then e^{0.05 (t - 50)} growth up to a cap at t = 190; dt = 0.25, floor 1, 5 %
// multiplicative and complex Gaussian floor noise. The window from the departure to 25 % of the
// maximum (t ~ 160) spans all three; one exponential over it has a rate near neither (checked:
// more than 40 % below 0.2 without the split). With the split the fit stops at the plateau and
// recovers the early rate within 10 % (a 10-time-unit window, 2 e-folds, noise 5 %: its error
// is ~1 %), the plateau is found between t = 7.5 and 12 (the kink is at 10; the criterion stops
// once the level is within its tolerance, a quarter of the rise, of the plateau: up to
// 0.25 * 2 / 0.2 = 2.5 time units early; later by the 5-sample smoothing), and the later growth is
// fitted separately, its rate 0.05 within 10 %.
TEST(ObservablesModeGrowth, PlateauSplitsTheGrowthWindow) {
  std::mt19937_64 rng(83);
  std::normal_distribution<double> G(0, 1);
  const double dt = 0.25, floor = 1.0;
  std::vector<double> t, amp;
  for (int i = 0; i < 1000; ++i) {
    const double ti = i * dt;
    const double plateau = 3.5 * std::exp(0.2 * 10.0);
    double sig = ti < 10   ? 3.5 * std::exp(0.2 * ti)
                 : ti < 50 ? plateau
                           : plateau * std::exp(0.05 * (std::min(ti, 190.0) - 50.0));
    sig *= 1 + 0.05 * G(rng);
    const std::complex<double> a =
        std::polar(sig, 0.3 * ti) + floor / std::sqrt(2.0) * std::complex<double>(G(rng), G(rng));
    t.push_back(ti);
    amp.push_back(std::abs(a));
  }
  const std::vector<double> fl{floor};
  obs::GrowthCriteria no_split;
  no_split.split_at_plateau = false;
  const auto g0 = obs::fit_growth_rate(t, amp, fl, no_split);
  ASSERT_TRUE(g0.ok) << g0.reason;
  EXPECT_FALSE(g0.split);
  EXPECT_LT(g0.rate, 0.6 * 0.2) << "without the split the fit spans the plateau";

  const auto g = obs::fit_growth_rate(t, amp, fl);
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_TRUE(g.split);
  EXPECT_NEAR(g.rate, 0.2, 0.1 * 0.2);
  EXPECT_GE(t[g.plateau_first], 7.5);
  EXPECT_LE(t[g.plateau_first], 12.0);
  EXPECT_EQ(g.last, g.plateau_first + 1);
  EXPECT_GT(t[g.plateau_last], 50.0);
  ASSERT_TRUE(g.after_ok);
  EXPECT_NEAR(g.after_rate, 0.05, 0.1 * 0.05);
  EXPECT_GE(g.after_first, g.plateau_last);
}

// A rise that levels off for good (no later growth) is not split: the window closes at the
// saturation point as before.
TEST(ObservablesModeGrowth, PlateauWithoutLaterGrowthIsNotSplit) {
  const auto s = growing(400, 1.0, 1e-3, 0.05, 1.0, 0.01, 0.05, 85);
  const auto g = obs::fit_growth_rate(s.t, s.amp, std::vector<double>{0.01});
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_FALSE(g.split);
}
