// Pressure tensor from window accumulators, the instantaneous kinetic pressure, and the reduced
// rheology.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "observables/pressure.hpp"
#include "observables/temperature.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
using granshear::Sym3;

TEST(ObservablesPressure, ReferenceScales) {
  // nu0 = (16/5) n sqrt(pi T), eta0 = (5/16) sqrt(T / pi); exact formulas.
  EXPECT_NEAR(obs::nu0(0.25, 1.0), 0.8 * std::sqrt(std::numbers::pi), 1e-15);
  EXPECT_NEAR(obs::eta0(4.0), 5.0 / 8.0 / std::sqrt(std::numbers::pi), 1e-15);
}

// P = (K + W) / (V dt): exact arithmetic. An ideal gas (W = 0, K = N T dt I) gives P = n T, Z = 1.
TEST(ObservablesPressure, WindowAverage) {
  const double V = 1000.0, dt = 2.5, N = 250, T = 1.2;
  Sym3 K{N * T * dt, N * T * dt, N * T * dt, 0, 0, 0};
  const Sym3 P0 = obs::pressure_tensor(K, Sym3{}, V, dt);
  EXPECT_NEAR(P0.xx, N / V * T, 1e-14);
  EXPECT_NEAR(obs::reduced_rheology(P0, N / V, T, 0.0).Z, 1.0, 1e-14);
  const Sym3 W{10, 20, 30, -4, 1, 2};
  const Sym3 P = obs::pressure_tensor(K, W, V, dt);
  EXPECT_NEAR(P.yy, (N * T * dt + 20) / (V * dt), 1e-14);
  EXPECT_NEAR(P.xy, -4 / (V * dt), 1e-14);
  EXPECT_NEAR(P.yz, 2 / (V * dt), 1e-14);
}

// Instantaneous kinetic pressure sum V V^T / V equals ((N - 1) T_ab + P_a P_b / N) / V exactly, and
// for a Maxwellian its trace / 3 is n T within the statistics of T (relative std
// sqrt(2 / (3 N)); tolerance 4 of those).
TEST(ObservablesPressure, KineticFallback) {
  const std::size_t N = 10000;
  const double L = 30.0, T = 0.7;
  const auto s = obs::testing::maxwellian_snapshot(N, L, T, 0.9, 51, /*zero_momentum=*/false);
  const Sym3 Pk = obs::kinetic_pressure_tensor(s);
  const auto kt = obs::kinetic_temperature(s);
  const double V = L * L * L;
  const auto& P = kt.momentum_peculiar;
  EXPECT_NEAR(Pk.xy, ((N - 1) * kt.tensor.xy + P.x * P.y / N) / V, 1e-12);
  EXPECT_NEAR(Pk.zz, ((N - 1) * kt.tensor.zz + P.z * P.z / N) / V, 1e-12);
  const double n = N / V;
  EXPECT_NEAR(Pk.trace() / 3, n * T, 4 * n * T * std::sqrt(2.0 / (3.0 * N)));
}

// Reduced quantities against hand-computed values (n = 0.25, T = 1, a = 0.5):
// nu0 = 0.8 sqrt(pi) = 1.417963, a* = 0.352618; eta0 = 0.176326, eta* = 0.1 / (eta0 0.5).
TEST(ObservablesPressure, ReducedRheology) {
  const Sym3 P{0.40, 0.30, 0.32, -0.10, 0.0, 0.0};
  const auto r = obs::reduced_rheology(P, 0.25, 1.0, 0.5);
  EXPECT_NEAR(r.p, 1.02 / 3, 1e-14);
  EXPECT_NEAR(r.Z, 1.02 / 3 / 0.25, 1e-14);
  EXPECT_NEAR(r.a_star, 0.5 / (0.8 * std::sqrt(std::numbers::pi)), 1e-14);
  EXPECT_NEAR(r.a_star, 0.352618, 1e-6);
  EXPECT_NEAR(r.eta_star, 0.1 / (5.0 / 16.0 / std::sqrt(std::numbers::pi) * 0.5), 1e-12);
  EXPECT_NEAR(r.N1, 0.10 / 0.25, 1e-14);
  EXPECT_NEAR(r.N2, -0.02 / 0.25, 1e-14);
  EXPECT_TRUE(std::isnan(obs::reduced_rheology(P, 0.25, 1.0, 0.0).eta_star));
}
