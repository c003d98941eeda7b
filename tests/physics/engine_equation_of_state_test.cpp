// Elastic hard-sphere fluid: the compressibility factor from the collision virial against
// Carnahan-Starling, and the collision rate against the virial (omega = 6 (Z - 1) sqrt(T/pi)).
#include <gtest/gtest.h>

#include <cstdio>

#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

double carnahan_starling(double density) {
  const double phi = M_PI * density / 6;
  return (1 + phi + phi * phi - phi * phi * phi) / std::pow(1 - phi, 3);
}

TEST(EquationOfState, MatchesCarnahanStarling) {
  // N = 864: finite-size corrections to Z are O(1/N) ~ 0.1 %. A window of 2e6 collisions gives a
  // statistical error of Z - 1 below 0.1 % (the virial per collision has a coefficient of variation
  // ~0.5 and T is fixed). CS itself is within ~0.2 % of simulation up to phi = 0.42. Together well
  // inside the 0.5 % required.
  const std::int64_t n = 864;
  for (double density : {0.25, 0.5, 0.8}) {
    const SystemState s0 = testing::melted_fluid(n, density, 0.0, 41, 200);
    EventEngine<ConstantAlpha> e(s0, ConstantAlpha{1.0});
    const Accumulators a0 = e.accumulators();
    e.run(s0.collisions + 2000000);
    const Accumulators a1 = e.accumulators();
    const double dt = a1.time - a0.time;
    const double T = (a1.kinetic.trace() - a0.kinetic.trace()) / (3.0 * (n - 1) * dt);
    const double z = 1 + (a1.virial.trace() - a0.virial.trace()) / (3.0 * n * T * dt);
    const double z_cs = carnahan_starling(density);
    std::printf("n = %.2f: Z = %.5f, CS %.5f (ratio %.5f); omega/omega_virial = %.5f\n", density,
                z, z_cs, z / z_cs, 2.0 * static_cast<double>(a1.collisions - a0.collisions) / (n * dt) /
                (6 * (z - 1) * std::sqrt(T / M_PI)));
    EXPECT_NEAR(z / z_cs, 1.0, 0.005) << "n = " << density << ": Z = " << z << ", CS " << z_cs;
    const double omega = 2.0 * static_cast<double>(a1.collisions - a0.collisions) / (n * dt);
    const double omega_virial = 6 * (z - 1) * std::sqrt(T / M_PI);
    EXPECT_NEAR(omega / omega_virial, 1.0, 0.005) << "n = " << density;
    EXPECT_NEAR(T, 1.0, 1e-9);  // elastic: the temperature does not move
  }
}

}  // namespace
}  // namespace granshear
