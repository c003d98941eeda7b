// Blocking (Flyvbjerg-Petersen) standard errors and the streaming mean/variance accumulator.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "observables/blocking.hpp"
#include "observables/running_stats.hpp"

namespace obs = granshear::observables;

namespace {

// Stationary AR(1): x_{t+1} = rho x_t + sqrt(1 - rho^2) e_t, unit variance.
std::vector<double> ar1(std::size_t n, double rho, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0, 1);
  std::vector<double> x(n);
  double v = G(rng);
  const double c = std::sqrt(1 - rho * rho);
  for (auto& e : x) {
    e = v;
    v = rho * v + c * G(rng);
  }
  return x;
}

// Exact variance of the mean of n samples of the unit AR(1).
double ar1_var_mean(std::size_t n, double rho) {
  const double nd = static_cast<double>(n);
  return ((1 + rho) / (1 - rho) -
          2 * rho * (1 - std::pow(rho, nd)) / (nd * (1 - rho) * (1 - rho))) /
         nd;
}

}  // namespace

// AR(1) with rho = 0.9: statistical inefficiency (1 + rho) / (1 - rho) = 19 (integrated
// autocorrelation time 9.5 samples). n = 2^20 samples. The criterion picks B = 1024 (B^3 > 2 n
// 19^2), 1024 blocks: the error of the SE estimate is 1 / sqrt(2 * 1023) = 2.2 %, the bias of
// blocks of 1024 for this process is 0.5 %; tolerance 10 % on the SE (4.5 of its standard
// deviations), 20 % on the inefficiency (its square), and |mean| < 4 true SE.
TEST(ObservablesBlocking, AR1KnownCorrelationTime) {
  const std::size_t n = std::size_t{1} << 20;
  const double rho = 0.9;
  const auto x = ar1(n, rho, 2024);
  const auto r = obs::block_average(x);
  const double se_true = std::sqrt(ar1_var_mean(n, rho));
  EXPECT_EQ(r.n_samples, n);
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.n_blocks, obs::kMinPlateauBlocks);
  EXPECT_EQ(r.block_size * r.n_blocks, n);
  EXPECT_NEAR(r.std_error / se_true, 1.0, 0.10);
  EXPECT_NEAR(r.statistical_inefficiency, (1 + rho) / (1 - rho), 0.2 * 19);
  EXPECT_NEAR(r.mean, 0.0, 4 * se_true);
  EXPECT_NEAR(r.naive_std_error, std::sqrt(r.variance / n), 1e-15);
  EXPECT_NEAR(r.variance, 1.0, 0.05);  // var of the variance estimate ~ 2 * 19 / n
  // The reported error of the error covers the deviation (4 of them, plus the 0.5 % bias).
  EXPECT_LT(std::abs(r.std_error - se_true), 4 * r.std_error_error + 0.005 * se_true);
}

// Uncorrelated samples: the blocked SE equals the naive one within the noise of the estimate.
TEST(ObservablesBlocking, WhiteNoise) {
  const auto x = ar1(1 << 16, 0.0, 7);
  const auto r = obs::block_average(x);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.std_error / r.naive_std_error, 1.0, 0.15);
  EXPECT_NEAR(r.std_error / (1.0 / std::sqrt(double(1 << 16))), 1.0, 0.15);
}

// The streaming levels are exactly the explicit block means (the trailing incomplete block
// dropped): compare level 3 (B = 8) of a series of 1003 samples with a direct computation.
TEST(ObservablesBlocking, StreamingLevelsMatchExplicitBlocks) {
  const auto x = ar1(1003, 0.5, 3);
  obs::BlockingAccumulator acc;
  for (double v : x) acc.add(v);
  const auto r = acc.result();
  std::vector<double> means;
  for (std::size_t b = 0; b + 8 <= x.size(); b += 8) {
    double s = 0;
    for (std::size_t i = b; i < b + 8; ++i) s += x[i];
    means.push_back(s / 8);
  }
  double m = 0;
  for (double v : means) m += v;
  m /= means.size();
  double var = 0;
  for (double v : means) var += (v - m) * (v - m);
  var /= means.size() - 1;
  const auto& L3 = r.levels[3];
  EXPECT_EQ(L3.block_size, 8u);
  EXPECT_EQ(L3.n_blocks, means.size());
  EXPECT_NEAR(L3.std_error, std::sqrt(var / means.size()), 1e-14);
  EXPECT_NEAR(L3.std_error_error, L3.std_error / std::sqrt(2.0 * (means.size() - 1)), 1e-15);
  double mean_all = 0;
  for (double v : x) mean_all += v;
  EXPECT_NEAR(r.mean, mean_all / x.size(), 1e-14);
}

// Too short for its correlation time (rho = 0.995: inefficiency 399 with 400 samples): flagged
// as not converged, and the fallback error is at least the naive one.
TEST(ObservablesBlocking, TooShortIsFlagged) {
  const auto x = ar1(400, 0.995, 5);
  const auto r = obs::block_average(x);
  EXPECT_FALSE(r.converged);
  EXPECT_GE(r.std_error, r.naive_std_error);
  EXPECT_GE(r.n_blocks, obs::kMinPlateauBlocks);
}

TEST(ObservablesBlocking, DegenerateInputs) {
  const auto e = obs::block_average(std::vector<double>{});
  EXPECT_EQ(e.n_samples, 0u);
  EXPECT_TRUE(std::isnan(e.mean));
  const auto c = obs::block_average(std::vector<double>(100, 3.0));
  EXPECT_EQ(c.mean, 3.0);
  EXPECT_EQ(c.std_error, 0.0);
  EXPECT_EQ(c.relative_stddev, 0.0);
}

// Welford against the two-pass formulas; merge equals one accumulator over the concatenation.
TEST(ObservablesRunningStats, MatchesTwoPassAndMerges) {
  const auto x = ar1(5000, 0.3, 9);
  obs::RunningStats a, b, all;
  for (std::size_t i = 0; i < x.size(); ++i) {
    (i < 1234 ? a : b).add(x[i] + 10.0);
    all.add(x[i] + 10.0);
  }
  double m = 0;
  for (double v : x) m += v + 10.0;
  m /= x.size();
  double var = 0, mn = 1e300, mx = -1e300;
  for (double v : x) {
    var += (v + 10 - m) * (v + 10 - m);
    mn = std::min(mn, v + 10);
    mx = std::max(mx, v + 10);
  }
  var /= x.size() - 1;
  EXPECT_NEAR(all.mean(), m, 1e-12);
  EXPECT_NEAR(all.variance(), var, 1e-10);
  EXPECT_EQ(all.min(), mn);
  EXPECT_EQ(all.max(), mx);
  EXPECT_NEAR(all.relative_stddev(), std::sqrt(var) / m, 1e-12);
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_NEAR(a.mean(), all.mean(), 1e-12);
  EXPECT_NEAR(a.variance(), all.variance(), 1e-10);
  EXPECT_EQ(a.min(), mn);
  obs::RunningStats empty;
  EXPECT_TRUE(std::isnan(empty.mean()));
  EXPECT_TRUE(std::isnan(empty.variance()));
}
