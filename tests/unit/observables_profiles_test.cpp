// Profiles along y and z on synthetic snapshots: the imposed shear profile, a planted u_x(z),
// uniform density and temperature.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "observables/profiles.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
using obs::testing::maxwellian_snapshot;

// N = 50000 in 10 bins (5000 per bin), a = 0.5, T = 1. In a y bin the lab u_x is a <y>_bin + <V_x>:
// std sqrt(T / n_b) = 0.014 from the velocities and a (w / sqrt 12) / sqrt(n_b) = 0.0041 from the
// particles' heights inside the bin (w = L / 10 = 2). Tolerances are 4 combined standard
// deviations per bin; T per bin has relative std sqrt(2 / (3 (n_b - 1))) = 0.0115; the density
// per bin is binomial, relative std ~ 1 / sqrt(n_b) = 0.014.
TEST(ObservablesProfiles, ShearProfileAlongY) {
  const std::size_t N = 50000;
  const double L = 20.0, a = 0.5, T = 1.0;
  const auto s = maxwellian_snapshot(N, L, T, a, 41);
  obs::Profiles p(10);
  p.measure(s);
  const auto& y = p.along_y();
  ASSERT_EQ(y.bins(), 10u);
  double total = 0;
  for (std::size_t b = 0; b < 10; ++b) {
    const double nb = y.count[b];
    total += nb;
    EXPECT_NEAR(y.center[b], -L / 2 + (b + 0.5) * 2.0, 1e-12);
    const double sd = std::sqrt(T / nb + a * a * (4.0 / 12.0) / nb);
    EXPECT_NEAR(y.ux_lab[b], a * y.center[b], 4 * sd) << "bin " << b;
    EXPECT_NEAR(y.ux[b], 0.0, 4 * std::sqrt(T / nb)) << "bin " << b;
    EXPECT_NEAR(y.uy[b], 0.0, 4 * std::sqrt(T / nb));
    EXPECT_NEAR(y.T[b], T, 4 * T * std::sqrt(2.0 / (3.0 * (nb - 1)))) << "bin " << b;
    const double n0 = N / (L * L * L);
    EXPECT_NEAR(y.density[b], n0, 4 * n0 / std::sqrt(nb));
    EXPECT_NEAR(y.density[b], nb / (L * L * 2.0), 1e-12);
  }
  EXPECT_EQ(total, double(N));
  // The shear profile is invisible along z (lab u_x averages a y over the whole height).
  const auto& z = p.along_z();
  for (std::size_t b = 0; b < 10; ++b) {
    // std of a y over a z slab: a L / sqrt(12 n_b) plus thermal.
    const double sd = std::sqrt(T / z.count[b] + a * a * L * L / 12.0 / z.count[b]);
    EXPECT_NEAR(z.ux_lab[b], 0.0, 4 * sd);
  }
}

// A planted u_x(z) = A sin(k z): the z profile of peculiar u_x is A sin(k z) averaged over the bin,
// i.e. A sin(k z_c) sinc(k w / 2) (w = bin width), within 4 sqrt(T / n_b); the bin's T is relative
// to its own mean flow, so it stays at T up to the flow variation inside the bin (A^2 k^2 w^2 / 72
// on average, < 0.002 here, added to the tolerance).
TEST(ObservablesProfiles, PlantedFlowAlongZ) {
  const std::size_t N = 40000;
  const double L = 20.0, A = 1.0, k = 2 * std::numbers::pi / L, T = 1.0;
  auto s = maxwellian_snapshot(N, L, T, 0.3, 43);
  for (std::size_t i = 0; i < N; ++i) s.v[i].x += A * std::sin(k * s.r[i].z);
  obs::Profiles p(16);
  p.measure(s);
  const auto& z = p.along_z();
  const double w = L / 16;
  const double sinc = std::sin(k * w / 2) / (k * w / 2);
  for (std::size_t b = 0; b < 16; ++b) {
    const double nb = z.count[b];
    EXPECT_NEAR(z.ux[b], A * std::sin(k * z.center[b]) * sinc, 4 * std::sqrt(T / nb)) << b;
    EXPECT_NEAR(z.T[b], T, 4 * T * std::sqrt(2.0 / (3.0 * (nb - 1))) + 0.002) << b;
  }
}

// Empty bins report NaN velocities and T; a bin with one particle has NaN T.
TEST(ObservablesProfiles, EmptyBins) {
  granshear::Snapshot s;
  s.L = 10;
  s.r = {{0, -4.9, 0}, {0, -4.8, 0}, {0, 4.9, 0}};
  s.v = {{1, 0, 0}, {-1, 0, 0}, {0.5, 0, 0}};
  obs::Profiles p(5);
  p.measure(s);
  const auto& y = p.along_y();
  EXPECT_EQ(y.count[0], 2);
  EXPECT_NEAR(y.ux_lab[0], 0.0, 1e-15);
  EXPECT_NEAR(y.T[0], 2.0 / 3.0, 1e-15);  // |V - Vbar|^2 = 1 + 1, dof 3 (2 - 1)
  EXPECT_TRUE(std::isnan(y.ux[2]));
  EXPECT_TRUE(std::isnan(y.T[2]));
  EXPECT_EQ(y.count[4], 1);
  EXPECT_TRUE(std::isnan(y.T[4]));
  EXPECT_NEAR(y.ux[4], 0.5, 1e-15);
  EXPECT_THROW(obs::Profiles(0), std::invalid_argument);
}
