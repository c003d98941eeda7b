#pragma once
// Departure of a mode amplitude from its noise floor, and its exponential growth rate.
//
// Inputs are equal-length series t[i], amp[i] = |a(t_i)| and floor[i] (the noise floor at t_i; a
// floor span of length 1 is used for every sample). t may be time or collisions: rates come out per
// unit of t.
//
// Departure (criterion explicit in DepartureCriteria): the first index i such that
// amp[j] > factor * floor[j] for every j in [i, i + sustain_samples). Default factor 3: pure noise
// has |a| / rms Rayleigh distributed, P(|a| > 3 rms) = exp(-9) = 1.2e-4 per sample, and requiring
// 5 consecutive samples rejects isolated spikes even when samples are correlated. Note: under shear
// the u_x mode is amplified above its floor without any instability (SPEC.md section 3), so a
// departure is a start time for the growth fit, not a verdict.
//
// Growth window (GrowthCriteria): from the departure index `first` to `last` (exclusive), the
// first index after `first` at which amp >= saturation_fraction * max(amp[first:]). Default
// saturation_fraction 0.25: the fit stays well below the saturated level (for a logistic approach
// to saturation the local growth rate is already rate * (1 - amp/amp_max), i.e. 25 % low at the
// window's end, and the least-squares rate 7 % low over a window of three e-folds, 11 % over two).
// The window must hold at least min_points samples and rise (sat level above the departure level).
// Fit: ordinary least squares of ln amp on t. rate_error_naive is the textbook OLS slope error.
// rate_error is the larger of it and the heteroscedasticity-consistent (White, HC1) error -- the
// noise of ln|a| is largest at the window's start, where the amplitude is near the floor and the
// leverage is high -- inflated by sqrt((1 + rho1) / (1 - rho1)) with rho1 the lag-1
// autocorrelation of the residuals (clamped to [0, 0.95]), the AR(1) correction for serially
// correlated residuals. Known bias: the window starts where noise first lifts the amplitude above
// the departure level, so the first points sit slightly high and the rate comes out low by a few
// per cent when the window spans only a few e-folds.
#include <cstddef>
#include <optional>
#include <span>

namespace granshear::observables {

struct DepartureCriteria {
  double factor = 3.0;
  std::size_t sustain_samples = 5;
};

std::optional<std::size_t> first_departure(std::span<const double> amp,
                                           std::span<const double> floor,
                                           const DepartureCriteria& c = {});

struct GrowthCriteria {
  DepartureCriteria departure{};
  double saturation_fraction = 0.25;
  std::size_t min_points = 8;
};

struct GrowthFit {
  bool ok = false;
  const char* reason = "";  // why not ok (static string)
  double rate = 0;          // d ln|a| / dt
  double rate_error = 0;    // with the residual-correlation correction
  double rate_error_naive = 0;
  double intercept = 0;  // ln|a| at t = 0
  double residual_rms = 0;
  double lag1_autocorrelation = 0;
  std::size_t first = 0, last = 0;  // fitted samples [first, last)
  std::size_t n_points = 0;
};

// Window chosen by the criteria above.
GrowthFit fit_growth_rate(std::span<const double> t, std::span<const double> amp,
                          std::span<const double> floor, const GrowthCriteria& c = {});
// Fit over a given window [first, last) (samples with amp <= 0 are skipped).
GrowthFit fit_exponential(std::span<const double> t, std::span<const double> amp, std::size_t first,
                          std::size_t last);

}  // namespace granshear::observables
