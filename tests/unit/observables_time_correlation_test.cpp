// Time-correlation matrices with block-averaged error bars, and the decay / oscillation fits, on
// complex Ornstein-Uhlenbeck processes with known correlation functions.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "observables/decay_fit.hpp"
#include "observables/time_correlation.hpp"
#include "unit/observables_synthetic.hpp"

namespace obs = granshear::observables;
using cd = std::complex<double>;
using obs::testing::complex_ou;

// Two components: A = complex OU (gamma = 0.5, omega = 2, dt = 0.1, E|A|^2 = 2), and
// B_t = c A_{t-d} + white noise (d = 3 samples). Exact:
//   C_AA(tau) = 2 e^{(-gamma + i omega) tau}
//   C_AB(tau) = <A(t+tau) conj(B(t))> = conj(c) C_AA(tau + d dt)
//   C_BA(tau) = c C_AA(tau - d dt)  (C_AA(-s) = conj C_AA(s))
// n = 2^17 samples (about 6500 correlation times). Every real and imaginary part over lags 0..40
// must lie within 5 of its block-averaged error bars (each bar is itself uncertain by ~5 %; the
// 5-sigma band keeps the false alarm per check below 1e-5), the bars must all have converged, and
// the chi^2 per degree of freedom of the deviations must be O(1) (0.3 .. 2: the error bars are
// neither absurdly large nor small; lags are correlated, so this is a loose band).
TEST(ObservablesTimeCorrelation, ComplexOUWithDelayedCopy) {
  const std::size_t n = std::size_t{1} << 17;
  const double gamma = 0.5, omega = 2.0, dt = 0.1, s2 = 2.0;
  const cd c{0.6, -0.8};
  const std::size_t d = 3;
  const auto A = complex_ou(n + d, gamma, omega, dt, s2, 101);
  std::mt19937_64 rng(103);
  std::normal_distribution<double> G(0, 1);
  std::vector<cd> samples(2 * n);
  for (std::size_t t = 0; t < n; ++t) {
    samples[2 * t] = A[t + d];
    samples[2 * t + 1] = c * A[t] + 0.3 * cd(G(rng), G(rng));
  }
  const auto C = obs::time_correlation(samples, 2, dt, {.max_lag = 40});
  ASSERT_EQ(C.n_lags, 41u);
  EXPECT_EQ(C.n_origins[0], n);
  EXPECT_EQ(C.n_origins[40], n - 40);
  auto caa = [&](double tau) {
    return tau >= 0 ? s2 * std::exp(cd(-gamma * tau, omega * tau))
                    : std::conj(s2 * std::exp(cd(gamma * tau, -omega * tau)));
  };
  double chi2 = 0;
  int dof = 0;
  for (std::size_t l = 0; l <= 40; ++l) {
    const double tau = l * dt;
    const cd expect[2][2] = {
        {caa(tau), std::conj(c) * caa(tau + d * dt)},
        {c * caa(tau - d * dt), std::norm(c) * caa(tau) + (l == 0 ? cd(2 * 0.09, 0) : cd(0, 0))}};
    for (std::size_t a = 0; a < 2; ++a) {
      for (std::size_t b = 0; b < 2; ++b) {
        const std::size_t k = C.index(l, a, b);
        EXPECT_TRUE(C.converged[k]);
        const cd dv = C.value[k] - expect[a][b];
        EXPECT_LT(std::abs(dv.real()), 5 * C.err_re[k]) << l << a << b;
        if (!(l == 0 && a == b)) {  // the imaginary part of an autocorrelation at 0 is exactly 0
          EXPECT_LT(std::abs(dv.imag()), 5 * C.err_im[k]) << l << a << b;
          chi2 += std::pow(dv.imag() / C.err_im[k], 2);
          ++dof;
        }
        chi2 += std::pow(dv.real() / C.err_re[k], 2);
        ++dof;
      }
    }
  }
  EXPECT_GT(chi2 / dof, 0.3);
  EXPECT_LT(chi2 / dof, 2.0);
}

TEST(ObservablesTimeCorrelation, WindowAndMeanSubtraction) {
  // A constant offset is removed by subtract_mean and the window limits the origins.
  auto A = complex_ou(20000, 1.0, 0.0, 0.1, 1.0, 107);
  for (auto& a : A) a += cd(5.0, 0.0);
  const auto raw = obs::time_correlation(A, 1, 0.1, {.first = 1000, .last = 11000, .max_lag = 5});
  const auto sub = obs::time_correlation(
      A, 1, 0.1, {.first = 1000, .last = 11000, .max_lag = 5, .subtract_mean = true});
  EXPECT_EQ(raw.n_origins[0], 10000u);
  EXPECT_NEAR(raw(0, 0, 0).real(), 26.0, 0.5);  // 25 + 1
  EXPECT_NEAR(sub(0, 0, 0).real(), 1.0, 0.1);
  EXPECT_THROW(obs::time_correlation(A, 3, 0.1), std::invalid_argument);
  EXPECT_THROW(obs::time_correlation(A, 1, 0.1, {.first = 5, .last = 6}), std::invalid_argument);
}

// Exact correlation functions: both models recover their parameters to round-off level.
TEST(ObservablesDecayFit, ExactFunctions) {
  std::vector<double> t;
  std::vector<cd> ce, cp;
  for (int l = 0; l < 60; ++l) {
    const double tau = 0.1 * l;
    t.push_back(tau);
    ce.push_back(cd(1.5, -0.5) * std::exp(cd(-0.7 * tau, -1.3 * tau)));
    cp.push_back(2.0 * std::exp(-0.4 * tau) * std::cos(3.0 * tau + 0.3));  // real damped cosine
  }
  const auto fe = obs::fit_decay(t, ce, {}, {}, obs::DecayModel::complex_exponential);
  ASSERT_TRUE(fe.ok);
  EXPECT_NEAR(fe.gamma, 0.7, 1e-6);
  EXPECT_NEAR(fe.omega, -1.3, 1e-6);
  EXPECT_NEAR(std::abs(fe.amplitude - cd(1.5, -0.5)), 0.0, 1e-6);
  const auto fp = obs::fit_decay(t, cp, {}, {}, obs::DecayModel::conjugate_pair);
  ASSERT_TRUE(fp.ok);
  EXPECT_NEAR(fp.gamma, 0.4, 1e-6);
  EXPECT_NEAR(fp.omega, 3.0, 1e-6);
  EXPECT_NEAR(std::abs(fp.amplitude - std::polar(1.0, 0.3)), 0.0, 1e-6);
  EXPECT_NEAR(std::abs(fp.amplitude_minus - std::polar(1.0, -0.3)), 0.0, 1e-6);
}

// Fits to estimated correlations. Statistics: n = 2^17 samples at dt = 0.1 of processes with
// correlation time 1/gamma = 2 (6500 correlation times). Over 12 independent seeds the fitted
// gamma scatters by 0.014 (2.8 %) and omega by 0.011 (0.6 %), and the jackknife errors (20 blocks)
// match that scatter (rms z-score 0.9 - 1.2), while the formal covariance errors are ~5 times too
// small (lags are correlated). Tolerances: 10 % on gamma (3.5 sigma), 3 % on omega (5 sigma), and
// within 4 jackknife errors.
//  (a) the complex OU itself, complex_exponential model: gamma = 0.5, omega = 2;
//  (b) its real part, x = Re A, whose autocorrelation is (s2/2) e^{-gamma t} cos(omega t) (a real
//      damped oscillation, like a sound mode at k along z), conjugate_pair model.
TEST(ObservablesDecayFit, EstimatedCorrelations) {
  const std::size_t n = std::size_t{1} << 17;
  const double gamma = 0.5, omega = 2.0, dt = 0.1;
  const auto A = complex_ou(n, gamma, omega, dt, 1.0, 109);
  const auto je = obs::fit_decay_jackknife(A, 1, dt, 0, 0, obs::DecayModel::complex_exponential,
                                           {.max_lag = 60});
  ASSERT_TRUE(je.ok);
  const auto& fe = je.fit;
  EXPECT_NEAR(fe.gamma, gamma, 0.10 * gamma);
  EXPECT_NEAR(fe.omega, omega, 0.03 * omega);
  EXPECT_NEAR(fe.gamma, gamma, 4 * je.gamma_error);
  EXPECT_NEAR(fe.omega, omega, 4 * je.omega_error);
  EXPECT_GT(je.gamma_error, fe.gamma_error);  // the formal error is optimistic
  EXPECT_EQ(je.n_blocks, 20u);
  // Same fit as fitting the correlation matrix directly.
  const auto C = obs::time_correlation(A, 1, dt, {.max_lag = 60});
  const auto direct = obs::fit_decay(C, 0, 0, obs::DecayModel::complex_exponential);
  EXPECT_NEAR(direct.gamma, fe.gamma, 1e-9);

  std::vector<cd> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = A[i].real();
  const auto jp =
      obs::fit_decay_jackknife(x, 1, dt, 0, 0, obs::DecayModel::conjugate_pair, {.max_lag = 60});
  ASSERT_TRUE(jp.ok);
  const auto& fp = jp.fit;
  EXPECT_NEAR(fp.gamma, gamma, 0.10 * gamma);
  EXPECT_NEAR(fp.omega, omega, 0.03 * omega);
  EXPECT_NEAR(fp.gamma, gamma, 4 * jp.gamma_error);
  EXPECT_NEAR(fp.omega, omega, 4 * jp.omega_error);
  // Amplitude of the cosine: |2 B+| = s2 / 2 = 0.5 (10 %: C(0) has ~1.5 % relative error).
  EXPECT_NEAR(2 * std::abs(fp.amplitude), 0.5, 0.05);
  // The single complex exponential cannot represent the real oscillation: much worse chi^2.
  const auto Cx = obs::time_correlation(x, 1, dt, {.max_lag = 60});
  const auto fe_wrong = obs::fit_decay(Cx, 0, 0, obs::DecayModel::complex_exponential);
  EXPECT_GT(fe_wrong.chi2, 10 * fp.chi2);
}

// Jackknife blocks must be longer than the longest lag.
TEST(ObservablesDecayFit, JackknifeNeedsLongBlocks) {
  const auto A = complex_ou(1000, 0.5, 0.0, 0.1, 1.0, 113);
  const auto j = obs::fit_decay_jackknife(A, 1, 0.1, 0, 0, obs::DecayModel::complex_exponential,
                                          {.max_lag = 60}, 20);
  EXPECT_FALSE(j.ok);
  EXPECT_TRUE(j.fit.ok);
}
