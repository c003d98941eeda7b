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
// the u_x mode is amplified above its floor without any instability (docs/model.md section 3), so a
// departure is a start time for the growth fit, not a verdict.
//
// Growth window (GrowthCriteria): from the departure index `first` to `last` (exclusive), the
// first index after `first` at which amp >= saturation_fraction * max(amp[first:]). Default
// saturation_fraction 0.25: the fit stays well below the saturated level (for a logistic approach
// to saturation the local growth rate is already rate * (1 - amp/amp_max), i.e. 25 % low at the
// window's end, and the least-squares rate 7 % low over a window of three e-folds, 11 % over two).
// The window must hold at least min_points samples and rise (sat level above the departure level).
// Plateau split (GrowthCriteria::plateau_*): a transient rise, e.g. the u_x lift-up, can level
// off and be followed much later by a second growth (the instability feeding the same mode); the
// window [first, last) would then span growth, plateau and growth, and one exponential fits
// none of them. On the centred 5-sample moving average y of ln amp, let p be the sample where
// the running maximum of y since `first` was last raised. The window is split at p when (1) the
// rise before it, y[p] - y[first], is at least plateau_min_rise (default ln 2: the mode at least
// doubled), and (2) over the next P = max(min_points, p - first) samples (a stretch at least as
// long as the growth before it) the running maximum rises by less than plateau_slope_fraction
// (default 0.25) of that rise -- the mean growth rate dropped at least four-fold -- and (3) the
// window goes on after the plateau (p + P < last), i.e. it grows again beyond it. The first
// such p is used: the fit is [first, p] (if it holds min_points samples, else "growth window
// shorter than min_points" as before); the growth after the plateau is fitted separately (the
// `after` fit, from the sample where y first exceeds the plateau's running maximum by the
// tolerance to the next saturation point) when it has min_points samples. Amplified noise on a
// plateau fluctuates; a plateau noisier than the tolerance is not split (the fit then spans it,
// as without the split): the criterion errs towards not splitting.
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
  bool split_at_plateau = true;
  double plateau_min_rise = 0.6931471805599453;  // ln 2
  double plateau_slope_fraction = 0.25;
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
  // Plateau split (fit_growth_rate only): the window was cut at a plateau at sample
  // plateau_first; growth resumed at plateau_last. after_* is the fit of the later growth
  // (after_ok false if it was too short or never rose again).
  bool split = false;
  std::size_t plateau_first = 0, plateau_last = 0;
  bool after_ok = false;
  double after_rate = 0, after_rate_error = 0;
  std::size_t after_first = 0, after_last = 0;
};

// Window chosen by the criteria above.
GrowthFit fit_growth_rate(std::span<const double> t, std::span<const double> amp,
                          std::span<const double> floor, const GrowthCriteria& c = {});
// Fit over a given window [first, last) (samples with amp <= 0 are skipped).
GrowthFit fit_exponential(std::span<const double> t, std::span<const double> amp, std::size_t first,
                          std::size_t last);

}  // namespace granshear::observables
