#pragma once
// Decay rate and frequency of a (complex) time-correlation function.
//
// Two models, both with a complex decay exponent and complex amplitudes:
//   complex_exponential:  C(t) = B exp((-gamma + i omega) t)            one eigenvalue
//   conjugate_pair:       C(t) = exp(-gamma t) (B+ e^{i omega t} + B- e^{-i omega t}), omega >= 0
// The pair is the damped oscillation of a propagating (sound) mode: an autocorrelation that is
// real by symmetry (under uniform shear with k along z, reflection z -> -z makes every
// autocorrelation real) has B- = conj(B+), i.e. |2 B+| e^{-gamma t} cos(omega t + arg B+). A
// single complex exponential fitted to such a function returns omega ~ 0.
// With this project's mode convention (coefficient of exp(-i k z), fourier_modes.hpp) a theory
// eigenvalue lambda of perturbations exp(+i k z) appears as gamma = -Re lambda,
// omega = -Im lambda in the complex_exponential model.
//
// Method: the model is linear in the amplitudes, so for each (gamma, omega) they are solved by
// weighted linear least squares (variable projection) with weights 1/err_re^2, 1/err_im^2 on the
// real and imaginary parts. chi^2(gamma, omega) is minimised by a grid (gamma in {0} and 40
// log-spaced values in [0.1 / t_span, 10 / dt]; omega uniformly in [0, pi/dt] (pair) or
// [-pi/dt, pi/dt]) followed by Nelder-Mead. Errors: from the covariance (J^T W J)^-1 of all real
// parameters, scaled by max(1, chi^2 / dof). The correlation estimates at different lags are
// strongly correlated (chi^2 / dof comes out far below 1), so these formal errors are optimistic,
// by a factor ~5 in the unit tests. Honest errors: fit_decay_jackknife, a delete-one-block
// jackknife over the time origins (the window split into n_blocks contiguous blocks, each much
// longer than the correlation time; each refit starts from the full fit).
#include <complex>
#include <cstddef>
#include <span>

#include "observables/time_correlation.hpp"

namespace granshear::observables {

enum class DecayModel { complex_exponential, conjugate_pair };

struct DecayFit {
  bool ok = false;
  DecayModel model = DecayModel::complex_exponential;
  double gamma = 0, omega = 0;
  double gamma_error = 0, omega_error = 0;
  std::complex<double> amplitude;        // B (complex_exponential) or B+ (pair)
  std::complex<double> amplitude_minus;  // B- (pair only)
  double chi2 = 0, chi2_reduced = 0;
  std::size_t n_points = 0;
};

// err_re / err_im: one standard error per point (empty spans: unit weights; non-positive entries
// are replaced by the smallest positive entry of either span, so the exactly-zero imaginary part
// of a real autocorrelation is held at zero with the best weight).
DecayFit fit_decay(std::span<const double> t, std::span<const std::complex<double>> C,
                   std::span<const double> err_re, std::span<const double> err_im,
                   DecayModel model);

// Element (a, b) of a correlation matrix over lags [lag_first, lag_last) (lag_last clamped).
DecayFit fit_decay(const TimeCorrelation& C, std::size_t a, std::size_t b, DecayModel model,
                   std::size_t lag_first = 0, std::size_t lag_last = static_cast<std::size_t>(-1));

struct JackknifeDecayFit {
  bool ok = false;
  DecayFit fit;                             // the fit to the full window (its formal errors kept)
  double gamma_error = 0, omega_error = 0;  // jackknife standard errors
  std::size_t n_blocks = 0;
};

// Correlation of components (a, b) of `samples` (layout of time_correlation) over the window of
// `opt`, fitted over lags [lag_first, opt.max_lag], with jackknife errors. Requires blocks longer
// than the longest lag (else ok = false and only `fit` is set).
JackknifeDecayFit fit_decay_jackknife(std::span<const std::complex<double>> samples,
                                      std::size_t n_components, double dt, std::size_t a,
                                      std::size_t b, DecayModel model,
                                      const CorrelationOptions& opt, std::size_t n_blocks = 20,
                                      std::size_t lag_first = 0);

}  // namespace granshear::observables
