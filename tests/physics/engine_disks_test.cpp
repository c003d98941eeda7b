// Hard disks (d = 2, docs/two-dimensions.md), against the 2-D theory of src/theory:
//  (1) the elastic equation of state from the collision virial against Henderson's,
//      Z = (1 + phi^2/8) / (1 - phi)^2, at two area fractions;
//  (2) homogeneous cooling (Haff's law) with the Sonine correction: the rate per unit time against
//      the theory's zeta0(n, T, alpha, d = 2), and the rate per collision against
//      (1 - alpha^2)(1 + 3 a2/16) / (2 (1 - a2/16)) with a2 = c*/2 from the theory;
//  (3) a sheared steady state: T / a^2 against the d = 2 Navier-Stokes energy balance;
//  and that the disks stay exactly in the plane (z = 0, v_z = 0) through all of it.
// Tolerances: k = 4 standard errors of each run's own block means (or of the mean over
// independent runs), plus a stated model error of the theory (given at each test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "support/block_statistics.hpp"
#include "support/engine_fixtures.hpp"
#include "theory/enskog.hpp"
#include "theory/uniform_shear.hpp"

namespace granshear {
namespace {

using Disks = EventEngine<ConstantAlpha, SmoothDisks>;
constexpr double kSigmas = 4;

using testing::mean_and_error;
using testing::MeanError;

void expect_planar(const SystemState& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_EQ(s.r[i].z, 0.0) << "disk " << i;
    ASSERT_EQ(s.v[i].z, 0.0) << "disk " << i;
    ASSERT_EQ(s.image[i][2], 0) << "disk " << i;
  }
}

double henderson(double phi) {
  return (1 + phi * phi / 8) / ((1 - phi) * (1 - phi));
}

// N = 780 (26 x 30 hexagonal), 20 blocks of 5e4 collisions (~130 collisions per disk each, far
// longer than the virial's correlation time). Model error: Henderson's form against simulation
// is within 0.3 % up to phi = 0.5 (Mulero, Cachadina & Solana, Mol. Phys. 107, 1457 (2009)), plus
// the O(1/N) finite-size shift of an N = 780 system (0.2 %).
TEST(Disks, EquationOfStateMatchesHenderson) {
  const std::int64_t n = 780;
  const int blocks = 20;
  const std::uint64_t per_block = 50000;
  for (double phi : {0.25, 0.5}) {
    const double density = theory::density_from_packing_fraction(phi, 2);
    const SystemState s0 = testing::melted_disks(n, density, 0.0, 61, 100);
    Disks e(s0, ConstantAlpha{1.0});
    std::vector<double> z_blocks;
    Accumulators prev = e.accumulators();
    double T = 0;
    for (int b = 1; b <= blocks; ++b) {
      e.run(s0.collisions + b * per_block);
      const Accumulators w = e.accumulators() - prev;
      prev = e.accumulators();
      EXPECT_EQ(w.kinetic.zz, 0.0);
      EXPECT_EQ(w.virial.zz, 0.0);
      T = w.kinetic.trace() / (2.0 * (n - 1) * w.time);
      z_blocks.push_back(1 + w.virial.trace() / (2.0 * n * T * w.time));
    }
    const MeanError z = mean_and_error(z_blocks);
    const double z_h = henderson(phi);
    const double tol = kSigmas * z.error + (0.003 + 0.002) * z_h;
    std::printf("phi = %.2f: Z = %.5f +- %.5f, Henderson %.5f (ratio %.5f, tolerance %.5f)\n", phi,
                z.mean, z.error, z_h, z.mean / z_h, tol);
    EXPECT_NEAR(z.mean, z_h, tol) << "phi = " << phi;
    EXPECT_NEAR(T, 1.0, 1e-9);  // elastic: the temperature does not move
    expect_planar(e.state());
  }
}

// Homogeneous cooling at n = 0.1 (phi = 0.079), alpha = 0.9, N = 224 (14 x 16, L = 47): 16
// independent runs of 20 collisions per disk (ln T falls by ~2), the first 5 skipped while a2
// relaxes. In the homogeneous cooling state T(t) = T0 / (1 + zeta0(T0) t / 2)^2 (zeta0 ~ sqrt(T)),
// so T^(-1/2) is linear in t with slope zeta0(n, T = 1) / 2, and ln T is linear in the collisions
// per disk C with slope -(1 - alpha^2)(1 + 3 a2/16) / (2 (1 - a2/16)) (d = 2). Model error: 1 %,
// the velocity correlations beyond molecular chaos (Luding et al., PRE 58, 3416 (1998)); the
// contact value (Henderson's) is within 0.1 % at this density. Denser or more inelastic disks
// leave the homogeneous state within this run's length (docs/two-dimensions.md: at n = 0.3 the
// rate per collision falls to 0.96 of the theory, at alpha = 0.5 to 0.80), so the test stays at
// n = 0.1, alpha = 0.9, where the Sonine correction (0.7 % of the rate) is below its resolution.
struct CoolingFit {
  double per_collision = 0, per_time = 0;
};
CoolingFit cooling_fit(std::uint64_t seed, double density, double alpha, std::int64_t n,
                       double c_first, int k_last) {
  const SystemState s0 = testing::melted_disks(n, density, 0.0, seed, 20);
  Disks e(s0, ConstantAlpha{alpha});
  const double t0 = profile_temperature(s0, 2);
  std::vector<double> c, l, t, u;
  for (int k = 1; k <= k_last; ++k) {
    e.run(s0.collisions + k * n / 4);  // C = k / 2
    const double cc = 0.5 * k;
    if (cc < c_first) continue;
    const double T = profile_temperature(e.state(), 2) / t0;
    c.push_back(cc);
    l.push_back(std::log(T));
    t.push_back((e.time() - s0.time) * std::sqrt(t0));  // in units of the start's thermal time
    u.push_back(1 / std::sqrt(T));
  }
  expect_planar(e.state());
  auto slope = [](const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = static_cast<double>(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      sx += x[i];
      sy += y[i];
      sxx += x[i] * x[i];
      sxy += x[i] * y[i];
    }
    return (m * sxy - sx * sy) / (m * sxx - sx * sx);
  };
  return {-slope(c, l), 2 * slope(t, u)};
}

TEST(Disks, HaffLawWithSonineCorrection) {
  const double alpha = 0.9, density = 0.1;
  const theory::ReducedCoefficients rc = theory::reduced_coefficients(density, alpha, 2);
  const double a2 = rc.cstar / 2;
  const double r = (1 - alpha * alpha) * (1 + 3 * a2 / 16) / (2 * (1 - a2 / 16));
  const double zeta0 = theory::enskog_coefficients(density, 1.0, alpha, 2).zeta0;
  std::vector<double> per_collision, per_time;
  for (std::uint64_t seed = 71; seed <= 86; ++seed) {
    const CoolingFit f = cooling_fit(seed, density, alpha, 224, 5, 40);
    per_collision.push_back(f.per_collision);
    per_time.push_back(f.per_time);
  }
  const MeanError pc = mean_and_error(per_collision), pt = mean_and_error(per_time);
  const double tol_c = kSigmas * pc.error + 0.01 * r;
  const double tol_t = kSigmas * pt.error + 0.011 * zeta0;
  std::printf(
      "d = 2, a2 = %.5f: rate per collision %.5f +- %.5f, theory %.5f (ratio %.4f, tolerance "
      "%.5f); zeta0 per time %.5f +- %.5f, theory %.5f (ratio %.4f, tolerance %.5f)\n",
      a2, pc.mean, pc.error, r, pc.mean / r, tol_c, pt.mean, pt.error, zeta0, pt.mean / zeta0,
      tol_t);
  EXPECT_NEAR(pc.mean, r, tol_c);
  EXPECT_NEAR(pt.mean, zeta0, tol_t);
}

// Uniform shear: the steady temperature at a fixed shear rate a against the d = 2 Navier-Stokes
// energy balance eta(n, T) a^2 = (d/2) n zeta0(n, T) T (theory/uniform_shear.hpp): T / a^2
// against 1 / a_b(T = 1)^2, i.e. T against T_b = 1 at a = a_b(T = 1). N = 224 (14 x 16) at n = 0.3
// (phi = 0.236, L = 27.3); after a transient of 200 collisions per disk, 20 blocks of 50
// collisions per disk. The balance is the first order of the gradient expansion and exact only
// as alpha -> 1: at the balance a*^2 = (a / nu0)^2 is proportional to 1 - alpha^2, and the next
// (Burnett) order, shear thinning, lowers the viscous heating and so T by a relative amount of
// that order. Allowance: 0.6 (1 - alpha^2) (measured with this test: 1 - T / T_b = 0.44, 0.54
// and 0.59 times 1 - alpha^2 at alpha = 0.95, 0.9 and 0.8, the coefficient growing with the
// higher orders), plus 4 standard errors; and T < T_b (the sign of shear thinning) by more than
// 3 standard errors.
struct ShearedResult {
  double ratio = 0, error = 0, a = 0;
};
ShearedResult sheared_ratio(double alpha, std::uint64_t seed) {
  const std::int64_t n = 224;
  const double density = 0.3;
  const double a = theory::energy_balance_shear_rate(density, 1.0, alpha, 2);
  const SystemState s0 = testing::melted_disks(n, density, a, seed, 20);
  Disks e(s0, ConstantAlpha{alpha});
  e.run(e.collisions() + 200 * n);
  std::vector<double> ratios;
  Accumulators prev = e.accumulators();
  for (int b = 0; b < 20; ++b) {
    e.run(e.collisions() + 50 * n);
    const Accumulators w = e.accumulators() - prev;
    prev = e.accumulators();
    EXPECT_EQ(w.kinetic.zz, 0.0);
    const double T = w.kinetic.trace() / (2.0 * (n - 1) * w.time);
    ratios.push_back(T / theory::energy_balance_temperature(density, a, alpha, 2));
  }
  expect_planar(e.state());
  const MeanError m = mean_and_error(ratios);
  return {m.mean, m.error, a};
}

TEST(Disks, ShearedTemperatureMatchesTheEnergyBalance) {
  for (const double alpha : {0.95, 0.9}) {
    const ShearedResult r = sheared_ratio(alpha, 81);
    const double tol = kSigmas * r.error + 0.6 * (1 - alpha * alpha);
    std::printf(
        "alpha = %.2f, a = %.5f: T / T_balance = %.4f +- %.4f (tolerance %.4f; 1 - ratio = "
        "%.3f (1 - alpha^2))\n",
        alpha, r.a, r.ratio, r.error, tol, (1 - r.ratio) / (1 - alpha * alpha));
    EXPECT_NEAR(r.ratio, 1.0, tol) << "alpha = " << alpha;
    EXPECT_LT(r.ratio + 3 * r.error, 1.0) << "alpha = " << alpha;
  }
}

}  // namespace
}  // namespace granshear
