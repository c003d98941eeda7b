// Least-squares fit of A sin(2 pi m z / L + phi) + c with the wavevector fixed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "observables/fourier_modes.hpp"
#include "observables/sine_fit.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
constexpr double kPi = std::numbers::pi;

// Noise-free points at irregular z: exact recovery (round-off), A >= 0 and phi in (-pi, pi] also
// for a negative planted amplitude (A sin(x + phi) = -A sin(x + phi - pi)).
TEST(ObservablesSineFit, ExactRecovery) {
  const double L = 17.0;
  std::vector<double> z, f, g;
  for (int i = 0; i < 50; ++i) {
    const double zi = -L / 2 + L * std::fmod(0.618034 * i, 1.0);
    z.push_back(zi);
    f.push_back(1.3 * std::sin(2 * kPi * zi / L + 2.5) + 0.2);
    g.push_back(-0.7 * std::sin(2 * 2 * kPi * zi / L - 0.4));
  }
  const auto r = obs::fit_sine(z, f, L);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.A, 1.3, 1e-12);
  EXPECT_NEAR(r.phi, 2.5, 1e-12);
  EXPECT_NEAR(r.c, 0.2, 1e-12);
  EXPECT_LT(r.residual_rms, 1e-12);
  EXPECT_EQ(r.n_points, 50u);
  const auto r2 = obs::fit_sine(z, g, L, /*m=*/2, /*with_offset=*/false);
  ASSERT_TRUE(r2.ok);
  EXPECT_NEAR(r2.A, 0.7, 1e-12);
  EXPECT_NEAR(r2.phi, -0.4 + kPi, 1e-12);
  EXPECT_EQ(r2.c, 0.0);
}

// Figure 3 of the study on a synthetic snapshot: peculiar v_x = A sin(k z + phi) + Maxwellian noise
// (T = 1), shear on. Least-squares standard errors: sd(A) = sqrt(2 T / N), sd(phi) = sd(A) / A
// (N = 13500 as in the study's large runs: 0.012 and 0.0081). Tolerances 4 sd; the residual rms is
// sqrt(T) within 4 sqrt(T / (2 N)). The Fourier mode measures the same amplitude (4 sd of the
// difference, both estimators see the same noise plus sampling noise <= sqrt(2) A / sqrt(N)).
TEST(ObservablesSineFit, NoisySnapshotAndModeAgree) {
  const std::size_t N = 13500;
  const double L = 37.8, A = 1.5, phi = -2.0, T = 1.0, k = 2 * kPi / L;
  auto s = obs::testing::maxwellian_snapshot(N, L, T, 0.85, 61);
  for (std::size_t i = 0; i < N; ++i) s.v[i].x += A * std::sin(k * s.r[i].z + phi);
  const auto r = obs::fit_peculiar_vx_vs_z(s);
  ASSERT_TRUE(r.ok);
  const double sdA = std::sqrt(2 * T / N);
  EXPECT_NEAR(r.A, A, 4 * sdA);
  EXPECT_NEAR(r.phi, phi, 4 * sdA / A);
  EXPECT_NEAR(r.c, 0.0, 4 * std::sqrt(T / N));
  EXPECT_NEAR(r.residual_rms, std::sqrt(T), 4 * std::sqrt(T / (2.0 * N)));
  obs::FourierModes fm({1});
  const auto& m = fm.measure(s)[0][obs::ModeField::ux];
  EXPECT_NEAR(m.amplitude(), r.A, 4 * std::sqrt(2 * T / N + 2 * A * A / N));
}

TEST(ObservablesSineFit, TooFewPoints) {
  std::vector<double> z{0.1, 0.2}, f{1.0, 2.0};
  EXPECT_FALSE(obs::fit_sine(z, f, 10.0).ok);
  EXPECT_TRUE(obs::fit_sine(z, f, 10.0, 1, false).ok);
}
