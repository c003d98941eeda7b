#include "observables/mode_growth.hpp"

#include <algorithm>
#include <cmath>

namespace granshear::observables {

namespace {

double floor_at(std::span<const double> floor, std::size_t i) {
  return floor.size() == 1 ? floor[0] : floor[i];
}

}  // namespace

std::optional<std::size_t> first_departure(std::span<const double> amp,
                                           std::span<const double> floor,
                                           const DepartureCriteria& c) {
  if (floor.empty() || (floor.size() != 1 && floor.size() < amp.size())) return std::nullopt;
  const std::size_t need = std::max<std::size_t>(c.sustain_samples, 1);
  std::size_t run = 0;
  for (std::size_t i = 0; i < amp.size(); ++i) {
    run = amp[i] > c.factor * floor_at(floor, i) ? run + 1 : 0;
    if (run == need) return i + 1 - need;
  }
  return std::nullopt;
}

GrowthFit fit_exponential(std::span<const double> t, std::span<const double> amp, std::size_t first,
                          std::size_t last) {
  GrowthFit g;
  last = std::min({last, t.size(), amp.size()});
  g.first = first;
  g.last = last;
  double st = 0, sy = 0;
  std::size_t n = 0;
  for (std::size_t i = first; i < last; ++i) {
    if (!(amp[i] > 0)) continue;
    st += t[i];
    sy += std::log(amp[i]);
    ++n;
  }
  g.n_points = n;
  if (n < 3) {
    g.reason = "fewer than 3 points in the growth window";
    return g;
  }
  const double tm = st / n, ym = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = first; i < last; ++i) {
    if (!(amp[i] > 0)) continue;
    const double dt = t[i] - tm;
    sxx += dt * dt;
    sxy += dt * (std::log(amp[i]) - ym);
  }
  if (!(sxx > 0)) {
    g.reason = "degenerate times in the growth window";
    return g;
  }
  g.rate = sxy / sxx;
  g.intercept = ym - g.rate * tm;
  // Residuals, their rms and lag-1 autocorrelation; heteroscedasticity-consistent variance.
  double rss = 0, c1 = 0, prev = 0, hc = 0;
  bool have_prev = false;
  for (std::size_t i = first; i < last; ++i) {
    if (!(amp[i] > 0)) continue;
    const double e = std::log(amp[i]) - (g.intercept + g.rate * t[i]);
    const double dt = t[i] - tm;
    rss += e * e;
    hc += dt * dt * e * e;
    if (have_prev) c1 += e * prev;
    prev = e;
    have_prev = true;
  }
  const double nd = static_cast<double>(n);
  g.residual_rms = std::sqrt(rss / nd);
  g.lag1_autocorrelation = rss > 0 ? c1 / rss : 0.0;
  g.rate_error_naive = std::sqrt(rss / (nd - 2) / sxx);
  const double rate_error_hc = std::sqrt(hc * nd / (nd - 2)) / sxx;  // HC1 (White) estimate
  const double rho = std::clamp(g.lag1_autocorrelation, 0.0, 0.95);
  g.rate_error = std::max(g.rate_error_naive, rate_error_hc) * std::sqrt((1 + rho) / (1 - rho));
  g.ok = true;
  return g;
}

GrowthFit fit_growth_rate(std::span<const double> t, std::span<const double> amp,
                          std::span<const double> floor, const GrowthCriteria& c) {
  GrowthFit g;
  const std::size_t n = std::min(t.size(), amp.size());
  if (floor.empty() || (floor.size() != 1 && floor.size() < n)) {
    g.reason = "floor must have one entry or one per sample";
    return g;
  }
  const auto start = first_departure(amp.first(n), floor, c.departure);
  if (!start) {
    g.reason = "the amplitude never departs from the noise floor";
    return g;
  }
  const std::size_t first = *start;
  double amax = 0;
  for (std::size_t i = first; i < n; ++i) amax = std::max(amax, amp[i]);
  const double sat = c.saturation_fraction * amax;
  if (!(sat > c.departure.factor * floor_at(floor, first))) {
    g.first = first;
    g.reason = "no growth: saturation level not above the departure level";
    return g;
  }
  std::size_t last = first + 1;
  while (last < n && amp[last] < sat) ++last;
  if (last - first < std::max<std::size_t>(c.min_points, 3)) {
    g.first = first;
    g.last = last;
    g.n_points = last - first;
    g.reason = "growth window shorter than min_points";
    return g;
  }
  return fit_exponential(t, amp, first, last);
}

}  // namespace granshear::observables
