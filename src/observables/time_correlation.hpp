#pragma once
// Time-correlation matrix of complex mode amplitudes sampled at equal time spacing dt:
//   C_ab(tau_l) = < A_a(t + tau_l) conj(A_b(t)) >,  tau_l = l dt,
// averaged over every time origin t in the stationary window [first, last) with t + tau_l inside
// it (n_origins(l) = last - first - l; the estimator is unbiased for a stationary series).
// Error bars: the products x_t = A_a(t + tau) conj(A_b(t)) form a correlated series in t; the
// standard error of their mean is taken by Flyvbjerg-Petersen blocking (blocking.hpp), separately
// for the real and imaginary parts. `converged` records whether both plateaus were reached
// (the window is long compared to the correlation time).
// subtract_mean (default false): modes at k != 0 have zero mean by translation invariance along z;
// subtracting the window mean only biases C by O(correlation time / window) unless the series
// drifts.
// Layout: samples[t * n_components + a] (row = one sampling time).
#include <complex>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace granshear::observables {

struct CorrelationOptions {
  std::size_t first = 0;
  std::size_t last = std::numeric_limits<std::size_t>::max();  // clamped to the series length
  std::size_t max_lag = 0;                                     // 0: (last - first) / 4
  bool subtract_mean = false;
};

struct TimeCorrelation {
  std::size_t n_components = 0;
  std::size_t n_lags = 0;  // lags 0 .. n_lags - 1
  double dt = 0;
  std::size_t first = 0, last = 0;
  std::vector<std::complex<double>> value;  // [(lag * nc + a) * nc + b]
  std::vector<double> err_re, err_im;
  std::vector<unsigned char> converged;
  std::vector<std::size_t> n_origins;  // per lag

  std::size_t index(std::size_t lag, std::size_t a, std::size_t b) const {
    return (lag * n_components + a) * n_components + b;
  }
  std::complex<double> operator()(std::size_t lag, std::size_t a, std::size_t b) const {
    return value[index(lag, a, b)];
  }
  double time(std::size_t lag) const { return static_cast<double>(lag) * dt; }
};

// Throws std::invalid_argument on an inconsistent layout or a window shorter than 2 samples.
TimeCorrelation time_correlation(std::span<const std::complex<double>> samples,
                                 std::size_t n_components, double dt,
                                 const CorrelationOptions& opt = {});

}  // namespace granshear::observables
