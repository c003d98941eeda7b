#include "observables/mode_growth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace granshear::observables {

namespace {

double floor_at(std::span<const double> floor, std::size_t i) {
  return floor.size() == 1 ? floor[0] : floor[i];
}

// The plateau criterion of the header: (p, resume) or nothing. y is the centred 5-sample moving
// average of ln amp (over the samples with amp > 0, within [0, n)).
std::optional<std::pair<std::size_t, std::size_t>> find_plateau(std::span<const double> amp,
                                                                std::size_t first, std::size_t last,
                                                                const GrowthCriteria& c) {
  const std::size_t n = amp.size();
  std::vector<double> y(n, 0.0);
  for (std::size_t i = first; i < n; ++i) {
    const std::size_t a0 = i >= first + 2 ? i - 2 : first, a1 = std::min(n, i + 3);
    double s = 0;
    std::size_t k = 0;
    for (std::size_t j = a0; j < a1; ++j) {
      if (amp[j] > 0) {
        s += std::log(amp[j]);
        ++k;
      }
    }
    y[i] = k ? s / static_cast<double>(k) : -std::numeric_limits<double>::infinity();
  }
  const std::size_t min_pts = std::max<std::size_t>(c.min_points, 3);
  double ymax = y[first];
  for (std::size_t p = first + 1; p < last; ++p) {
    if (!(y[p] > ymax)) continue;  // candidates: where the running maximum is raised
    ymax = y[p];
    const double rise = ymax - y[first];
    if (!(rise >= c.plateau_min_rise)) continue;
    const std::size_t P = std::max(min_pts, p - first);
    if (p + P >= last) break;  // the window must go on beyond the plateau
    // Does the running maximum stay within the tolerance over (p, p + P]?
    const double tol = c.plateau_slope_fraction * rise;
    bool flat = true;
    for (std::size_t j = p + 1; j <= p + P; ++j) {
      if (y[j] > ymax + tol) {
        flat = false;
        break;
      }
    }
    if (!flat) continue;
    std::size_t resume = p + P;
    while (resume < n && !(y[resume] > ymax + tol)) ++resume;
    return std::make_pair(p, resume);
  }
  return std::nullopt;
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
  const std::size_t min_pts = std::max<std::size_t>(c.min_points, 3);
  if (c.split_at_plateau && last - first >= min_pts) {
    if (const auto pl = find_plateau(amp.first(n), first, last, c)) {
      const std::size_t p = pl->first, resume = pl->second;
      // The growth after the plateau, up to the next saturation point.
      std::size_t after_last = resume + 1;
      while (after_last < n && amp[after_last] < sat) ++after_last;
      GrowthFit after;
      if (resume < n && after_last - resume >= min_pts) {
        after = fit_exponential(t, amp, resume, after_last);
      }
      GrowthFit g1;
      if (p + 1 - first < min_pts) {
        g1.first = first;
        g1.last = p + 1;
        g1.n_points = p + 1 - first;
        g1.reason = "growth window shorter than min_points";
      } else {
        g1 = fit_exponential(t, amp, first, p + 1);
      }
      g1.split = true;
      g1.plateau_first = p;
      g1.plateau_last = resume;
      g1.after_ok = after.ok;
      g1.after_rate = after.rate;
      g1.after_rate_error = after.rate_error;
      g1.after_first = after.ok ? after.first : 0;
      g1.after_last = after.ok ? after.last : 0;
      return g1;
    }
  }
  if (last - first < min_pts) {
    g.first = first;
    g.last = last;
    g.n_points = last - first;
    g.reason = "growth window shorter than min_points";
    return g;
  }
  return fit_exponential(t, amp, first, last);
}

}  // namespace granshear::observables
