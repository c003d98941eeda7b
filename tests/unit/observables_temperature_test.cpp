// Temperature relative to the imposed profile, the kinetic tensor, momenta, and the local-flow
// temperature, on synthetic Maxwellian snapshots.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "observables/local_temperature.hpp"
#include "observables/temperature.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
using granshear::Snapshot;
using granshear::Vec3;
using obs::testing::maxwellian_snapshot;

// T from N particles has 3 (N - 1) degrees of freedom: relative std sqrt(2 / (3 (N - 1))). A
// diagonal element T_aa has N - 1: relative std sqrt(2 / (N - 1)); an off-diagonal element has
// std T / sqrt(N - 1). Tolerances are 4 of these standard deviations (two-sided false-alarm
// probability 6e-5 per check; the seeds are fixed, so the tests are deterministic anyway).
TEST(ObservablesTemperature, MaxwellianTemperatureAndTensor) {
  const std::size_t N = 20000;
  const double T = 1.7;
  const auto s = maxwellian_snapshot(N, 40.0, T, 0.0, 11);
  const auto k = obs::kinetic_temperature(s);
  const double nm1 = static_cast<double>(N - 1);
  EXPECT_EQ(k.N, N);
  EXPECT_NEAR(k.T, T, 4 * T * std::sqrt(2.0 / (3.0 * nm1)));
  for (double d : {k.tensor.xx, k.tensor.yy, k.tensor.zz}) {
    EXPECT_NEAR(d, T, 4 * T * std::sqrt(2.0 / nm1));
  }
  for (double o : {k.tensor.xy, k.tensor.xz, k.tensor.yz}) {
    EXPECT_NEAR(o, 0.0, 4 * T / std::sqrt(nm1));
  }
  EXPECT_NEAR(k.tensor.trace() / 3.0, k.T, 1e-12);
}

// The temperature is relative to the imposed profile a y: adding the shear flow to the lab
// velocities of the same peculiar state changes neither T nor the tensor (exact up to round-off).
TEST(ObservablesTemperature, RelativeToImposedProfile) {
  const auto still = maxwellian_snapshot(5000, 20.0, 1.0, 0.0, 5);
  const auto sheared = maxwellian_snapshot(5000, 20.0, 1.0, 0.8, 5);
  const auto a = obs::kinetic_temperature(still), b = obs::kinetic_temperature(sheared);
  EXPECT_NEAR(a.T, b.T, 1e-12);
  EXPECT_NEAR(a.tensor.xy, b.tensor.xy, 1e-12);
  EXPECT_NEAR(a.tensor.xx, b.tensor.xx, 1e-12);
  // The lab-frame T would include the flow: <(a y)^2> = a^2 L^2 / 12 = 21 here; check we are far
  // from it.
  EXPECT_LT(b.T, 1.2);
  // Peculiar momentum is zero (zeroed state); lab momentum picks up a sum y.
  double sum_y = 0;
  for (const auto& r : sheared.r) sum_y += r.y;
  EXPECT_NEAR(b.momentum_peculiar.x, 0.0, 1e-9);
  EXPECT_NEAR(b.momentum_peculiar.y, 0.0, 1e-9);
  EXPECT_NEAR(b.momentum_lab.x, 0.8 * sum_y, 1e-9);
  EXPECT_NEAR(b.momentum_lab.y, 0.0, 1e-9);
}

// The N - 1 normalisation is unbiased, also when the sample mean is not zero (mean subtracted).
// Average of T over M = 4000 snapshots of N = 5 particles: E T = T exactly; the relative std of one
// estimate is sqrt(2 / 12), of the average sqrt(2 / 12 / M) = 0.0065; tolerance 4 of those. With
// N instead of N - 1 the average would be 0.8 T, 31 standard deviations away.
TEST(ObservablesTemperature, UnbiasedForSmallN) {
  const std::size_t N = 5, M = 4000;
  double sum = 0;
  for (std::size_t m = 0; m < M; ++m) {
    const auto s = maxwellian_snapshot(N, 10.0, 2.0, 0.3, 1000 + m, /*zero_momentum=*/false);
    sum += obs::kinetic_temperature(s).T;
  }
  const double mean = sum / M;
  EXPECT_NEAR(mean, 2.0, 4 * 2.0 * std::sqrt(2.0 / (3.0 * (N - 1)) / M));
}

TEST(ObservablesTemperature, TooFewParticles) {
  const auto s = maxwellian_snapshot(1, 10.0, 1.0, 0.0, 3);
  EXPECT_TRUE(std::isnan(obs::kinetic_temperature(s).T));
}

// T_local with 3 (N - B_nonempty) degrees of freedom is unbiased at any bin occupancy. N = 4000
// particles in 20 x 20 bins (10 per bin): the naive 3 N normalisation would be 10 % low. The
// estimator's relative std is sqrt(2 / dof) = 0.013 with dof = 3 (N - 400); tolerance 4 of those.
TEST(ObservablesLocalTemperature, UnbiasedWithFewParticlesPerBin) {
  const std::size_t N = 4000;
  const double T = 0.9;
  const auto s = maxwellian_snapshot(N, 30.0, T, 0.5, 21);
  obs::LocalFlowTemperature lt(20);
  const auto r = lt.measure(s);
  EXPECT_GT(r.nonempty_bins, 390u);
  EXPECT_EQ(r.degrees_of_freedom, 3 * (N - r.nonempty_bins));
  EXPECT_NEAR(r.T, T, 4 * T * std::sqrt(2.0 / r.degrees_of_freedom));
}

// A planted u_x(z) = A sin(k z + phi) raises the study's T by A^2 / 6 but not T_local: the bins in
// z remove the mean flow. Residual from the flow variation inside a z bin of width w = L / B: var =
// A^2 k^2 w^2 / 24 on average (linearised), i.e. T_local - T ~ A^2 k^2 w^2 / 72 = 0.0086 here;
// tolerance: 4 statistical standard deviations plus that residual.
TEST(ObservablesLocalTemperature, RemovesPlantedFlow) {
  const std::size_t N = 20000;
  const double L = 40.0, T = 1.0, A = 2.0, phi = 0.4, k = 2 * std::numbers::pi / L;
  auto s = maxwellian_snapshot(N, L, T, 0.7, 33);
  for (std::size_t i = 0; i < N; ++i) s.v[i].x += A * std::sin(k * s.r[i].z + phi);
  const auto study = obs::kinetic_temperature(s);
  EXPECT_NEAR(study.T, T + A * A / 6.0, 0.05);
  obs::LocalFlowTemperature lt(16);
  const auto r = lt.measure(s);
  const double w = L / 16;
  const double resid = A * A * k * k * w * w / 72.0;
  EXPECT_NEAR(r.T, T + resid, 4 * T * std::sqrt(2.0 / r.degrees_of_freedom) + resid);
}

TEST(ObservablesLocalTemperature, RejectsBadBins) {
  EXPECT_THROW(obs::LocalFlowTemperature(0), std::invalid_argument);
}
