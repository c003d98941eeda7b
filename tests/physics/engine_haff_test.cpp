// Homogeneous cooling (a = 0), N = 500, n = 0.25, alpha = 0.9: ln T falls linearly with the
// number of collisions per particle C, at the rate r = (1 - alpha^2)(1 + 3 a2/16) / (3 (1 - a2/16))
// with a2 the van Noije-Ernst Sonine coefficient.
#include <gtest/gtest.h>

#include <cstdio>

#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

TEST(HomogeneousCooling, HaffRatePerCollision) {
  const double alpha = 0.9;
  const double a2 = 16 * (1 - alpha) * (1 - 2 * alpha * alpha) /
                    (81 - 17 * alpha + 30 * alpha * alpha * (1 - alpha));
  const double r = (1 - alpha * alpha) * (1 + 3 * a2 / 16) / (3 * (1 - a2 / 16));
  // Four independent runs of C = 120 each (3e4 collisions): the energy lost per collision has a
  // coefficient of variation ~1.3, so the fitted slope has ~0.4 % statistical error; velocity
  // correlations at this density shift the rate by ~1 %. Tolerance 2 %.
  const std::int64_t n = 500;
  double sum_c = 0, sum_l = 0, sum_cc = 0, sum_cl = 0;
  int count = 0;
  for (std::uint64_t seed : {51, 52, 53, 54}) {
    const SystemState s0 = testing::melted_fluid(n, 0.25, 0.0, seed, 20);
    EventEngine<ConstantAlpha> e(s0, ConstantAlpha{alpha});
    const double t0 = profile_temperature(s0);
    for (int k = 1; k <= 60; ++k) {
      e.run(s0.collisions + k * 500);  // C = 2 k
      const double c = 2.0 * k * 500 / n;
      if (c < 10) continue;  // let the Sonine coefficient a2 relax from its elastic value 0
      const double l = std::log(profile_temperature(e.state()) / t0);
      sum_c += c;
      sum_l += l;
      sum_cc += c * c;
      sum_cl += c * l;
      ++count;
    }
  }
  const double slope = (count * sum_cl - sum_c * sum_l) / (count * sum_cc - sum_c * sum_c);
  std::printf("Haff rate per collision: measured %.5f, theory %.5f (ratio %.4f)\n", -slope, r,
              -slope / r);
  EXPECT_NEAR(-slope / r, 1.0, 0.02) << "measured " << -slope << " expected " << r;
}

}  // namespace
}  // namespace granshear
