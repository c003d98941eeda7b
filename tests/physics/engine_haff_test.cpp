// Homogeneous cooling (a = 0), N = 500, n = 0.25, alpha = 0.9: ln T falls linearly with the
// number of collisions per particle C, at the rate r = (1 - alpha^2)(1 + 3 a2/16) / (3 (1 - a2/16))
// with a2 the van Noije-Ernst Sonine coefficient.
//
// Tolerance: k = 4 standard errors of the mean slope over this test's 8 independent runs, plus
// the stated model error of the Enskog rate per collision: velocity correlations beyond the
// molecular-chaos assumption shift it by about 1 % at n sigma^3 = 0.25 (Luding, Huthmann, McNamara
// & Zippelius, PRE 58, 3416 (1998)).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

constexpr double kSigmas = 4;
constexpr double kModelError = 0.01;  // relative

// Least-squares slope of ln T against C for one run of C = 120 (3e4 collisions), skipping C < 10
// while a2 relaxes from its elastic value 0.
double haff_slope(std::uint64_t seed, double alpha) {
  const std::int64_t n = 500;
  const SystemState s0 = testing::melted_fluid(n, 0.25, 0.0, seed, 20);
  EventEngine<ConstantAlpha> e(s0, ConstantAlpha{alpha});
  const double t0 = profile_temperature(s0);
  double sum_c = 0, sum_l = 0, sum_cc = 0, sum_cl = 0;
  int count = 0;
  for (int k = 1; k <= 60; ++k) {
    e.run(s0.collisions + k * 500);  // C = 2 k
    const double c = 2.0 * k * 500 / n;
    if (c < 10) continue;
    const double l = std::log(profile_temperature(e.state()) / t0);
    sum_c += c;
    sum_l += l;
    sum_cc += c * c;
    sum_cl += c * l;
    ++count;
  }
  return (count * sum_cl - sum_c * sum_l) / (count * sum_cc - sum_c * sum_c);
}

TEST(HomogeneousCooling, HaffRatePerCollision) {
  const double alpha = 0.9;
  const double a2 = 16 * (1 - alpha) * (1 - 2 * alpha * alpha) /
                    (81 - 17 * alpha + 30 * alpha * alpha * (1 - alpha));
  const double r = (1 - alpha * alpha) * (1 + 3 * a2 / 16) / (3 * (1 - a2 / 16));
  std::vector<double> rates;
  for (std::uint64_t seed = 51; seed <= 58; ++seed) rates.push_back(-haff_slope(seed, alpha));
  double mean = 0, ss = 0;
  for (double x : rates) mean += x / rates.size();
  for (double x : rates) ss += (x - mean) * (x - mean);
  const double error = std::sqrt(ss / (rates.size() - 1) / rates.size());
  const double tolerance = kSigmas * error + kModelError * r;
  std::printf(
      "Haff rate per collision: measured %.5f +- %.5f, theory %.5f (ratio %.4f, "
      "tolerance %.5f)\n",
      mean, error, r, mean / r, tolerance);
  EXPECT_NEAR(mean, r, tolerance);
}

}  // namespace
}  // namespace granshear
