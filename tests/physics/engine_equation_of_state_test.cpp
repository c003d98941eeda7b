// Elastic hard-sphere fluid: the compressibility factor from the collision virial against
// Carnahan-Starling, and the collision rate against the virial (omega = 6 (Z - 1) sqrt(T/pi)).
//
// Tolerances: k = 4 standard errors of this run's own block means (20 blocks of 1e5 collisions:
// a block spans ~230 collisions per sphere, far longer than the virial's correlation time of a few
// mean free times, so blocks are independent), plus for Z the stated model error of
// Carnahan-Starling against simulation up to packing fraction 0.42 (0.3 %, e.g. Kolafa, Labik &
// Malijevsky, PCCP 6, 2335 (2004)) and the O(1/N) finite-size shift at N = 864 (0.1 %).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "support/block_statistics.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

constexpr double kSigmas = 4;
constexpr double kModelError = 0.003 + 0.001;  // CS accuracy + finite size, relative

double carnahan_starling(double density) {
  const double phi = M_PI * density / 6;
  return (1 + phi + phi * phi - phi * phi * phi) / std::pow(1 - phi, 3);
}

using testing::mean_and_error;
using testing::MeanError;

TEST(EquationOfState, MatchesCarnahanStarling) {
  const std::int64_t n = 864;
  const int blocks = 20;
  const std::uint64_t per_block = 100000;
  for (double density : {0.25, 0.5, 0.8}) {
    const SystemState s0 = testing::melted_fluid(n, density, 0.0, 41, 200);
    EventEngine<ConstantAlpha> e(s0, ConstantAlpha{1.0});
    std::vector<double> z_blocks, ratio_blocks;
    Accumulators prev = e.accumulators();
    double T = 0;
    for (int b = 1; b <= blocks; ++b) {
      e.run(s0.collisions + b * per_block);
      const Accumulators w = e.accumulators() - prev;
      prev = e.accumulators();
      T = w.kinetic.trace() / (3.0 * (n - 1) * w.time);
      const double z = 1 + w.virial.trace() / (3.0 * n * T * w.time);
      const double omega = 2.0 * static_cast<double>(w.collisions) / (n * w.time);
      z_blocks.push_back(z);
      ratio_blocks.push_back(omega / (6 * (z - 1) * std::sqrt(T / M_PI)));
    }
    const MeanError z = mean_and_error(z_blocks);
    const MeanError ratio = mean_and_error(ratio_blocks);
    const double z_cs = carnahan_starling(density);
    const double z_tol = kSigmas * z.error + kModelError * z_cs;
    std::printf(
        "n = %.2f: Z = %.5f +- %.5f, CS %.5f (tolerance %.5f); omega/omega_virial = "
        "%.5f +- %.5f\n",
        density, z.mean, z.error, z_cs, z_tol, ratio.mean, ratio.error);
    EXPECT_NEAR(z.mean, z_cs, z_tol) << "n = " << density;
    EXPECT_NEAR(ratio.mean, 1.0, kSigmas * ratio.error) << "n = " << density;
    EXPECT_NEAR(T, 1.0, 1e-9);  // elastic: the temperature does not move
  }
}

}  // namespace
}  // namespace granshear
