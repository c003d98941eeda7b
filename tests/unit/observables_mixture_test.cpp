// Mass-weighted observables of mixtures (Snapshot::mass given, docs/mixtures.md): the
// temperature tensor about the centre-of-mass velocity, the momenta, the local temperature,
// the profiles' centre-of-mass velocities and the momentum modes, against sums written out
// here; and unit masses give exactly (bit for bit) what no masses give.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "core/rng.hpp"
#include "observables/fourier_modes.hpp"
#include "observables/local_temperature.hpp"
#include "observables/profiles.hpp"
#include "observables/temperature.hpp"

namespace granshear::observables {
namespace {

Snapshot random_snapshot(std::size_t n, bool masses, std::uint64_t seed = 7) {
  Rng rng(seed);
  Snapshot s;
  s.L = 6;
  s.shear_rate = 0.3;
  for (std::size_t i = 0; i < n; ++i) {
    s.r.push_back(
        {(rng.uniform() - 0.5) * s.L, (rng.uniform() - 0.5) * s.L, (rng.uniform() - 0.5) * s.L});
    s.v.push_back({rng.normal() + 0.2, rng.normal() - 0.1, rng.normal()});
    s.image.push_back({0, 0, 0});
    if (masses) s.mass.push_back(i % 3 == 0 ? 2.5 : 0.4);
  }
  return s;
}

TEST(ObservablesMixture, TemperatureAboutTheCentreOfMassVelocity) {
  const Snapshot s = random_snapshot(40, true);
  double M = 0;
  Vec3 P, Plab;
  for (std::size_t i = 0; i < s.size(); ++i) {
    M += s.mass[i];
    P += s.mass[i] * s.peculiar(i);
    Plab += s.mass[i] * s.v[i];
  }
  const Vec3 u = P * (1.0 / M);
  double txx = 0, txy = 0, sum2 = 0, ke = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 V = s.peculiar(i), d = V - u;
    txx += s.mass[i] * d.x * d.x;
    txy += s.mass[i] * d.x * d.y;
    sum2 += s.mass[i] * norm2(d);
    ke += 0.5 * s.mass[i] * norm2(V);
  }
  const KineticTemperature kt = kinetic_temperature(s);
  EXPECT_NEAR(kt.T, sum2 / (3.0 * 39), 1e-12);
  EXPECT_NEAR(kt.tensor.xx, txx / 39, 1e-12);
  EXPECT_NEAR(kt.tensor.xy, txy / 39, 1e-12);
  EXPECT_NEAR(kt.kinetic_energy_peculiar, ke, 1e-12);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(kt.momentum_peculiar[a], P[a], 1e-12);
    EXPECT_NEAR(kt.momentum_lab[a], Plab[a], 1e-12);
  }
  // Unweighted, the answer differs (the test can tell).
  Snapshot u1 = s;
  u1.mass.clear();
  EXPECT_GT(std::abs(kinetic_temperature(u1).T - kt.T), 0.02 * kt.T);
}

TEST(ObservablesMixture, LocalTemperatureAndProfilesUseCentreOfMassVelocities) {
  const Snapshot s = random_snapshot(200, true);
  // One bin per axis: the local temperature is the global one with N - 1 degrees of freedom.
  LocalFlowTemperature one(1);
  EXPECT_NEAR(one.measure(s).T, kinetic_temperature(s).T, 1e-12);
  Profiles p(1);
  p.measure(s);
  const KineticTemperature kt = kinetic_temperature(s);
  double M = 0;
  for (double m : s.mass) M += m;
  EXPECT_NEAR(p.along_y().ux[0], kt.momentum_peculiar.x / M, 1e-12);
  EXPECT_NEAR(p.along_y().uy[0], kt.momentum_peculiar.y / M, 1e-12);
  EXPECT_NEAR(p.along_z().ux_lab[0], kt.momentum_lab.x / M, 1e-12);
  EXPECT_NEAR(p.along_y().T[0], kt.T, 1e-12);
  EXPECT_EQ(p.along_y().count[0], 200.0);
}

TEST(ObservablesMixture, VelocityModesAreMomentumModes) {
  const Snapshot s = random_snapshot(100, true);
  FourierModes modes({1, 2});
  const auto& ms = modes.measure(s);
  double M = 0, e_sum = 0;
  for (double m : s.mass) M += m;
  for (int q = 0; q < 2; ++q) {
    const double k = 2 * std::numbers::pi * (q + 1) / s.L;
    std::complex<double> ux = 0, n = 0, e = 0;
    e_sum = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::complex<double> w = std::polar(1.0, k * s.r[i].z);
      ux += s.mass[i] * s.peculiar(i).x * w;
      n += w;
      const double ei = s.mass[i] * norm2(s.peculiar(i)) / 3;
      e += ei * w;
      e_sum += ei;
    }
    const double Tbar = e_sum / 100;
    EXPECT_NEAR(std::abs(ms[q][ModeField::ux].value - 2.0 / M * ux), 0, 1e-12);
    EXPECT_NEAR(std::abs(ms[q][ModeField::density].value - 2.0 / 100 * n), 0, 1e-12);
    EXPECT_NEAR(std::abs(ms[q][ModeField::temperature].value - 2.0 / 100 * (e - Tbar * n)), 0,
                1e-12);
    EXPECT_NEAR(ms[q][ModeField::ux].floor, 2 * std::sqrt(Tbar / M), 1e-12);
  }
}

TEST(ObservablesMixture, UnitMassesGiveExactlyTheIdenticalGrainValues) {
  const Snapshot plain = random_snapshot(150, false);
  Snapshot ones = plain;
  ones.mass.assign(plain.size(), 1.0);
  const KineticTemperature a = kinetic_temperature(plain), b = kinetic_temperature(ones);
  EXPECT_EQ(a.T, b.T);
  EXPECT_EQ(a.tensor.xy, b.tensor.xy);
  EXPECT_EQ(a.momentum_lab.x, b.momentum_lab.x);
  LocalFlowTemperature la(3), lb(3);
  EXPECT_EQ(la.measure(plain).T, lb.measure(ones).T);
  Profiles pa(4), pb(4);
  pa.measure(plain);
  pb.measure(ones);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(pa.along_y().ux_lab[k], pb.along_y().ux_lab[k]);
    EXPECT_EQ(pa.along_z().T[k], pb.along_z().T[k]);
  }
  FourierModes ma({1, 3}), mb({1, 3});
  const auto& xa = ma.measure(plain);
  const auto& xb = mb.measure(ones);
  for (int q = 0; q < 2; ++q) {
    for (int f = 0; f < kNumModeFields; ++f) {
      EXPECT_EQ(xa[q].field[f].value, xb[q].field[f].value);
      EXPECT_EQ(xa[q].field[f].floor, xb[q].field[f].floor);
    }
  }
}

}  // namespace
}  // namespace granshear::observables
