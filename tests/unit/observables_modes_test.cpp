// Fourier modes along z: normalisation, phase convention, planted fields, and the noise floors by
// Monte Carlo.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "observables/fourier_modes.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
using granshear::Snapshot;
using obs::ModeField;
using obs::testing::maxwellian_snapshot;
using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// Exact normalisation: particles evenly spaced in z (a quadrature that is exact for the
// harmonics used), f = mean + A cos(k z + phi) for each field, no noise: A_f = A e^{-i phi} to
// round-off, for m = 1, 2, 3 and with the other harmonics absent.
TEST(ObservablesModes, ExactNormalisationAndPhase) {
  const std::size_t N = 600;
  const double L = 12.0;
  Snapshot s;
  s.L = L;
  s.shear_rate = 0.5;
  s.r.resize(N);
  s.v.resize(N);
  const int m = 2;
  const double k = 2 * kPi * m / L, A = 0.3, phi = 0.7;
  for (std::size_t j = 0; j < N; ++j) {
    const double z = -0.5 * L + (j + 0.5) * L / N;
    const double y = 0.25 * L * std::sin(1.0 * j);  // arbitrary heights
    s.r[j] = {0.0, y, z};
    const double f = A * std::cos(k * z + phi);
    // u_x on top of the imposed flow a y; u_y, u_z with other amplitudes and phases.
    s.v[j] = {s.shear_rate * y + f, 2 * A * std::cos(k * z + phi + 1.0),
              -A * std::cos(k * z + phi)};
  }
  obs::FourierModes fm({1, 2, 3});
  const auto& ms = fm.measure(s);
  ASSERT_EQ(ms.size(), 3u);
  EXPECT_EQ(ms[1].m, 2);
  EXPECT_NEAR(ms[1].k, k, 1e-14);
  const cd e = std::polar(A, -phi);
  EXPECT_NEAR(std::abs(ms[1][ModeField::ux].value - e), 0.0, 1e-12);
  EXPECT_NEAR(ms[1][ModeField::ux].amplitude(), A, 1e-12);
  EXPECT_NEAR(ms[1][ModeField::ux].phase(), -phi, 1e-12);
  EXPECT_NEAR(std::abs(ms[1][ModeField::uy].value - std::polar(2 * A, -phi - 1.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(ms[1][ModeField::uz].value + e), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(ms[1][ModeField::density].value), 0.0, 1e-12);  // uniform
  for (int q : {0, 2}) {
    EXPECT_NEAR(ms[q][ModeField::ux].amplitude(), 0.0, 1e-12) << "m index " << q;
  }
}

// Noise floors by Monte Carlo: M = 4000 snapshots of N = 256 independent particles (uniform,
// Maxwellian at T = 1.3, momentum not removed). The mean of |A|^2 over the snapshots estimates
// floor^2; |A|^2 / floor^2 is close to exponential (std = mean), so the relative error of the
// average is 1/sqrt(M) = 1.6 %; tolerance 4/sqrt(M) = 6.3 %. For velocity and density the floor
// is exact; for the temperature mode Tbar is the sample mean, an O(1/N) = 0.4 % effect.
// Checked for every field and m = 1, 2; also the Rayleigh tail P(|A| > 2 floor) = exp(-4).
TEST(ObservablesModes, NoiseFloorsByMonteCarlo) {
  const std::size_t N = 256, M = 4000;
  const double T = 1.3, L = 10.0;
  obs::FourierModes fm({1, 2});
  std::array<std::array<double, obs::kNumModeFields>, 2> sum{};
  std::size_t tail = 0;
  for (std::size_t s = 0; s < M; ++s) {
    const auto snap = maxwellian_snapshot(N, L, T, 0.0, 7000 + s, /*zero_momentum=*/false);
    const auto& ms = fm.measure(snap);
    for (int q = 0; q < 2; ++q) {
      for (int f = 0; f < obs::kNumModeFields; ++f) {
        sum[q][f] += std::norm(ms[q].field[f].value);
      }
    }
    if (ms[0][ModeField::ux].amplitude() > 2 * obs::velocity_mode_floor(T, N)) ++tail;
  }
  const double expected[obs::kNumModeFields] = {
      obs::density_mode_floor(N), obs::temperature_mode_floor(T, N), obs::velocity_mode_floor(T, N),
      obs::velocity_mode_floor(T, N), obs::velocity_mode_floor(T, N)};
  EXPECT_NEAR(expected[0], 2.0 / 16.0, 1e-15);
  EXPECT_NEAR(expected[2], 2.0 * std::sqrt(T / 256.0), 1e-15);
  EXPECT_NEAR(expected[1], 2.0 * std::sqrt(2.0 / 3.0) * T / 16.0, 1e-15);
  for (int q = 0; q < 2; ++q) {
    for (int f = 0; f < obs::kNumModeFields; ++f) {
      const double ratio = sum[q][f] / M / (expected[f] * expected[f]);
      EXPECT_NEAR(ratio, 1.0, 4.0 / std::sqrt(double(M)))
          << "field " << obs::mode_field_name(ModeField(f)) << " m index " << q;
    }
  }
  // Binomial with p = exp(-4) = 0.0183: std sqrt(p (1 - p) / M) = 0.0021; 4 of those.
  const double p = std::exp(-4.0);
  EXPECT_NEAR(double(tail) / M, p, 4 * std::sqrt(p * (1 - p) / M));
}

// The floors reported with the modes use Tbar = sum |V|^2 / (3 N).
TEST(ObservablesModes, ReportedFloors) {
  const auto s = maxwellian_snapshot(1000, 10.0, 2.0, 0.3, 9);
  obs::FourierModes fm({1});
  const auto& m = fm.measure(s)[0];
  double sq = 0;
  for (std::size_t i = 0; i < s.size(); ++i) sq += norm2(s.peculiar(i));
  const double Tbar = sq / (3.0 * 1000);
  EXPECT_NEAR(m.Tbar, Tbar, 1e-12);
  EXPECT_NEAR(m[ModeField::ux].floor, 2 * std::sqrt(Tbar / 1000), 1e-14);
  EXPECT_NEAR(m[ModeField::density].floor, 2 / std::sqrt(1000.0), 1e-14);
  EXPECT_NEAR(m[ModeField::temperature].floor, 2 * std::sqrt(2.0 / 3.0) * Tbar / std::sqrt(1000.0),
              1e-14);
}

// A planted u_x(z) = A sin(k z + phi) on Maxwellian noise, random positions, shear on: the mode is
// A e^{-i (phi - pi/2)} (sin x = cos(x - pi/2)). Per-component noise: thermal floor / sqrt 2 =
// sqrt(2 T / N) plus the sampling noise of the signal with random positions, <= sqrt(2) A /
// sqrt(N); |error| < 4 sqrt(sum of squares) fails with probability exp(-8) = 3e-4.
TEST(ObservablesModes, PlantedSineInUx) {
  const std::size_t N = 20000;
  const double L = 30.0, T = 1.0, A = 0.5, phi = -1.1, k = 2 * kPi / L;
  auto s = maxwellian_snapshot(N, L, T, 0.6, 17);
  for (std::size_t i = 0; i < N; ++i) s.v[i].x += A * std::sin(k * s.r[i].z + phi);
  obs::FourierModes fm({1, 2});
  const auto& ms = fm.measure(s);
  const cd expected = std::polar(A, -(phi - kPi / 2));
  const double sd = std::sqrt(2 * T / N + 2 * A * A / N);
  EXPECT_LT(std::abs(ms[0][ModeField::ux].value - expected), 4 * sd);
  // Nothing at m = 2 beyond noise (Rayleigh, P(> 4 floor) = e^-16).
  EXPECT_LT(ms[1][ModeField::ux].amplitude(), 4 * ms[1][ModeField::ux].floor);
  EXPECT_LT(ms[0][ModeField::uy].amplitude(), 4 * ms[0][ModeField::uy].floor);
}

namespace {

// Positions with density proportional to 1 + eps cos(k z + phi) (rejection sampling), Maxwellian
// velocities with the local temperature T0 (1 + tau cos(k z + psi)).
Snapshot modulated(std::size_t N, double L, double eps, double phi, double T0, double tau,
                   double psi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-0.5 * L, 0.5 * L), U01(0, 1);
  std::normal_distribution<double> G(0, 1);
  const double k = 2 * kPi / L;
  Snapshot s;
  s.L = L;
  while (s.r.size() < N) {
    const double z = U(rng);
    if (U01(rng) * (1 + std::abs(eps)) > 1 + eps * std::cos(k * z + phi)) continue;
    const double sT = std::sqrt(T0 * (1 + tau * std::cos(k * z + psi)));
    s.r.push_back({U(rng), U(rng), z});
    s.v.push_back({sT * G(rng), sT * G(rng), sT * G(rng)});
  }
  return s;
}

}  // namespace

// Density mode of a planted modulation: eps e^{-i phi}. Per-component noise <= sqrt(2 / N);
// tolerance 4 sqrt(2/N) (P(exceed) <= e^-8). The temperature mode of the same, isothermal, state
// stays at its floor: the subtraction of Tbar removes the density contribution (without it the
// "temperature" mode would read T eps = 0.4, 35 floors). P(|A_T| > 4 floor) = e^-16.
TEST(ObservablesModes, DensityModeAndIsothermalTemperatureMode) {
  const std::size_t N = 30000;
  const auto s = modulated(N, 25.0, 0.4, 0.9, 1.0, 0.0, 0.0, 23);
  obs::FourierModes fm({1});
  const auto& m = fm.measure(s)[0];
  EXPECT_LT(std::abs(m[ModeField::density].value - std::polar(0.4, -0.9)), 4 * std::sqrt(2.0 / N));
  EXPECT_LT(m[ModeField::temperature].amplitude(), 4 * m[ModeField::temperature].floor);
}

// Temperature mode of a planted T(z) = T0 (1 + tau cos(k z + psi)) at uniform density: T0 tau
// e^{-i psi}. Per-component noise: floor / sqrt 2 = sqrt(4/3) T0 / sqrt(N) plus signal sampling
// noise <= sqrt(2) T0 tau / sqrt(N); tolerance 4 sqrt(sum of squares).
TEST(ObservablesModes, PlantedTemperatureMode) {
  const std::size_t N = 30000;
  const double T0 = 0.8, tau = 0.3, psi = 2.0;
  const auto s = modulated(N, 25.0, 0.0, 0.0, T0, tau, psi, 29);
  obs::FourierModes fm({1});
  const auto& m = fm.measure(s)[0];
  const double sd = std::sqrt(4.0 / 3.0 * T0 * T0 / N + 2 * T0 * T0 * tau * tau / N);
  EXPECT_LT(std::abs(m[ModeField::temperature].value - std::polar(T0 * tau, -psi)), 4 * sd);
  EXPECT_LT(m[ModeField::density].amplitude(), 4 * m[ModeField::density].floor);
}

TEST(ObservablesModes, RejectsBadModeNumbers) {
  EXPECT_THROW(obs::FourierModes({}), std::invalid_argument);
  EXPECT_THROW(obs::FourierModes({1, 0}), std::invalid_argument);
  EXPECT_STREQ(obs::mode_field_name(ModeField::uz), "uz");
}

// Along y: a field planted along y is measured exactly by the y modes and is invisible to the z
// modes, and the reverse; the peculiar u_x (v_x - a y) is what the u_x mode along y sees, so
// the imposed flow a y itself, which is not periodic, does not leak into it.
TEST(ObservablesModes, AlongYSeesOnlyTheGradientDirection) {
  const std::size_t n1 = 40;
  const double L = 10.0, A = 0.2, phi = 0.4;
  const double k = 2 * kPi / L;
  Snapshot s;
  s.L = L;
  s.shear_rate = 0.8;
  for (std::size_t a = 0; a < n1; ++a) {
    for (std::size_t b = 0; b < n1; ++b) {
      const double y = -0.5 * L + (a + 0.5) * L / n1;
      const double z = -0.5 * L + (b + 0.5) * L / n1;
      s.r.push_back({0.0, y, z});
      s.v.push_back({s.shear_rate * y + A * std::cos(k * y + phi), 0.0, 0.0});
    }
  }
  obs::FourierModes along_y({1}, obs::ModeAxis::y), along_z({1});
  EXPECT_EQ(along_y.axis(), obs::ModeAxis::y);
  const obs::ModeSet& my = along_y.measure(s).front();
  const obs::ModeSet& mz = along_z.measure(s).front();
  EXPECT_NEAR(std::abs(my[ModeField::ux].value - std::polar(A, -phi)), 0.0, 1e-12);
  EXPECT_NEAR(mz[ModeField::ux].amplitude(), 0.0, 1e-12);
  for (std::size_t j = 0; j < s.r.size(); ++j) {
    s.v[j] = {s.shear_rate * s.r[j].y + A * std::cos(k * s.r[j].z + phi), 0.0, 0.0};
  }
  EXPECT_NEAR(along_y.measure(s).front()[ModeField::ux].amplitude(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(along_z.measure(s).front()[ModeField::ux].value - std::polar(A, -phi)), 0.0,
              1e-12);
}
