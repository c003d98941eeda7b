// Elastic equilibrium fluid (alpha = 1, a = 0), n = 0.25: the hydrodynamic modes of the
// simulation against the Enskog linear theory, through the mode analysis of `granshear modes`
// (analysis/mode_analysis.hpp, docs/modes.md).
//
//  * shear mode: decay rate of the transverse-current autocorrelation = nu k^2 with the Enskog
//    viscosity;
//  * sound: frequency of the longitudinal-current autocorrelation = c k with the adiabatic Enskog
//    sound speed c, taken from the theory's linear operator at alpha = 1 (its long-wave limit,
//    theory::long_wave_sound_speed);
//  * mass conservation in the measured generator: K_{n,uz} = i k (normalisation check);
// each within 4 standard errors of the combined estimate, the errors being the jackknife errors
// of this run (two-sided probability ~6e-5 per check for a Gaussian estimate). The run must be
// long enough for the checks to mean something: 4 errors below 10 % (shear), 5 % (sound) and
// 3 % (mass).
//
// Choice of N and length. N = 2048 (L = 20.16, k = 2 pi / L = 0.312, k l = 0.2 with the mean
// free path l = 0.63): small enough that the run covers many shear relaxation times
// (1/(nu k^2) = 10.3) in CI time, large enough that k is hydrodynamic: in exploratory runs the
// shear and sound rates at k = 0.31 agree with Navier-Stokes within their errors, while at
// 2k = 0.62 the shear decay is ~10 % fast and the sound frequency ~13 % high (generalised
// hydrodynamics), so the checks are for m = 1 only. The cube is isotropic at a = 0, so
// wavevectors along x, y and z are analysed (three series of one run), each with two transverse
// polarisations: six shear estimates and three sound estimates. The finite-k correction (+2-3 %
// on the shear rate, scaled by k^2 from 2k), the first Sonine approximation of the Enskog
// viscosity (~2 %) and Navier-Stokes damping against dispersion for the sound frequency are
// within about 1.5 errors of this run (shear error ~1.7 %, sound ~0.4 %). The run: 16000 time
// units = 4.1e7 collisions, about 60 s on one core at 7e5 collisions/s.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "analysis/mode_analysis.hpp"
#include "rules/constant_alpha.hpp"
#include "support/engine_fixtures.hpp"
#include "support/mode_recording.hpp"
#include "theory/linear_operator.hpp"
#include "theory/mode_correlation.hpp"

namespace granshear {
namespace {

struct Combined {
  double mean = 0, error = 0;
  int n = 0;
};

// Inverse-variance weighted mean.
Combined combine(const std::vector<std::pair<double, double>>& v) {
  double sw = 0, swx = 0;
  for (const auto& [x, e] : v) {
    const double w = 1.0 / (e * e);
    sw += w;
    swx += w * x;
  }
  return {swx / sw, 1.0 / std::sqrt(sw), static_cast<int>(v.size())};
}

TEST(ModesEquilibrium, ShearDecayAndSoundFrequencyMatchEnskog) {
  const std::int64_t N = 2048;
  const double n = 0.25, dt = 0.5, duration = 16000;
  const SystemState s0 = testing::melted_fluid(N, n, 0.0, 20240901, 20);
  EventEngine<ConstantAlpha> engine(s0, ConstantAlpha{1.0});
  const std::vector<analysis::ModeSeries> series =
      testing::record_modes(engine, duration, dt, 3, {1}, 1.0);

  std::vector<std::pair<double, double>> shear, sound, mass;
  double nuk2 = 0, ck = 0, k = 0, im_lambda = 0;
  for (std::size_t d = 0; d < series.size(); ++d) {
    const analysis::ModeAnalysis a = analysis::analyse_modes(series[d]);
    ASSERT_TRUE(a.window.ok);
    EXPECT_TRUE(a.window.stationary) << a.window.stationarity;
    ASSERT_EQ(a.modes.size(), 1u);
    const analysis::ModeResult& mr = a.modes[0];
    ASSERT_TRUE(mr.correlations) << mr.correlation_note;
    k = mr.k;
    const theory::LinearizedHydrodynamics op(a.density, a.theory.T, 1.0, 0.0);
    nuk2 = op.kinematic_viscosity() * k * k;
    ck = theory::long_wave_sound_speed(op) * k;
    for (const analysis::BranchFit& b : mr.branches) {
      if (b.branch == "shear_x" || b.branch == "shear_y") {
        ASSERT_TRUE(b.ok) << b.branch << ": " << b.note;
        shear.emplace_back(b.gamma, b.gamma_error);
        std::printf("direction %zu %s: gamma = %.5f +- %.5f (nu k^2 = %.5f)\n", d, b.branch.c_str(),
                    b.gamma, b.gamma_error, nuk2);
      }
      if (b.branch == "sound") {
        ASSERT_TRUE(b.ok) << b.note;
        sound.emplace_back(b.omega, b.omega_error);
        im_lambda = b.theory_omega;
        std::printf(
            "direction %zu sound: omega = %.5f +- %.5f, gamma = %.5f +- %.5f (c k = "
            "%.5f, Navier-Stokes Im lambda = %.5f, Re lambda = %.5f)\n",
            d, b.omega, b.omega_error, b.gamma, b.gamma_error, ck, b.theory_omega, -b.theory_gamma);
      }
    }
    const analysis::GeneratorEstimate& g = mr.longitudinal_generator;
    ASSERT_TRUE(g.ok) << g.note;
    // K_{n,uz}: row n (0), column uz (2) of the 3 x 3 block.
    mass.emplace_back(g.K[2].imag(), g.K_err_im[2]);
  }
  const Combined cs = combine(shear), cw = combine(sound), cm = combine(mass);
  std::printf(
      "shear: gamma = %.5f +- %.5f over %d estimates; nu k^2 = %.5f (Enskog nu = %.5f); "
      "ratio %.4f +- %.4f\n",
      cs.mean, cs.error, cs.n, nuk2, nuk2 / (k * k), cs.mean / nuk2, cs.error / nuk2);
  std::printf(
      "sound: omega = %.5f +- %.5f over %d; c k = %.5f (c = %.5f); ratio %.4f +- %.4f; "
      "Navier-Stokes Im lambda(k) / c k = %.4f\n",
      cw.mean, cw.error, cw.n, ck, ck / k, cw.mean / ck, cw.error / ck, im_lambda / ck);
  std::printf("mass conservation: K_n,uz = %.5f i +- %.5f (theory i k = %.5f i)\n", cm.mean,
              cm.error, k);
  constexpr double kSigmas = 4.0;
  ASSERT_LT(kSigmas * cs.error / nuk2, 0.10) << "the run does not resolve the shear rate";
  ASSERT_LT(kSigmas * cw.error / ck, 0.05) << "the run does not resolve the sound frequency";
  ASSERT_LT(kSigmas * cm.error / k, 0.03) << "the run does not resolve K_n,uz";
  EXPECT_NEAR(cs.mean, nuk2, kSigmas * cs.error);
  EXPECT_NEAR(cw.mean, ck, kSigmas * cw.error);
  EXPECT_NEAR(cm.mean, k, kSigmas * cm.error);
}

}  // namespace
}  // namespace granshear
