// Steps 1 and 2 of the mode analysis (mode_analysis.hpp): the stage on a uniform time grid, and
// the stationary window with its tests.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "analysis/mode_analysis_internal.hpp"
#include "observables/blocking.hpp"

namespace granshear::analysis::detail {

Grid uniform_grid(const ModeSeries& s, const std::vector<std::size_t>& mj) {
  const std::size_t n = s.samples();
  Grid g;
  std::vector<double> d;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double x = s.time[i + 1] - s.time[i];
    if (x > 0) d.push_back(x);
  }
  if (d.size() < 8)
    throw std::invalid_argument("mode analysis: fewer than 8 distinct sample times");
  std::vector<double> ds = d;
  std::nth_element(ds.begin(), ds.begin() + static_cast<std::ptrdiff_t>(ds.size() / 2), ds.end());
  const double dt = ds[ds.size() / 2];
  const double tol = 1e-6 * dt;
  // Longest run of consecutive samples spaced by dt.
  std::size_t best_a = 0, best_len = 1, a = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const bool on = std::abs((s.time[i + 1] - s.time[i]) - dt) <= tol;
    if (!on) a = i + 1;
    const std::size_t len = i + 2 - a;
    if (on && len > best_len) best_len = len, best_a = a;
  }
  g.dt = dt;
  g.A.resize(mj.size());
  if (static_cast<double>(best_len) >= 0.9 * static_cast<double>(n) - 3) {
    for (std::size_t i = best_a; i < best_a + best_len; ++i) {
      g.t.push_back(s.time[i]);
      g.T.push_back(s.T[i]);
      for (std::size_t j = 0; j < mj.size(); ++j) {
        for (int f = 0; f < NF; ++f) g.A[j].push_back(s.amplitude[mj[j]][i * NF + f]);
      }
    }
    std::ostringstream o;
    o << "sampled by time every dt = " << text_g(dt, 6) << " (" << best_len << " of " << n
      << " samples on the grid; samples off it, at stage start or end, dropped)";
    g.how = o.str();
    return g;
  }
  // Sampled by collisions (spacing varies with the collision rate): linear interpolation.
  double dmin = *std::min_element(d.begin(), d.end()), dmax = *std::max_element(d.begin(), d.end());
  const double t0 = s.time.front(), t1 = s.time.back();
  const auto ng = static_cast<std::size_t>(std::floor((t1 - t0) / dt + 1e-9)) + 1;
  std::size_t r = 0;
  for (std::size_t q = 0; q < ng; ++q) {
    const double tq = t0 + static_cast<double>(q) * dt;
    while (r + 2 < n && s.time[r + 1] <= tq) ++r;
    const double span = s.time[r + 1] - s.time[r];
    const double w = span > 0 ? std::clamp((tq - s.time[r]) / span, 0.0, 1.0) : 1.0;
    g.t.push_back(tq);
    g.T.push_back((1 - w) * s.T[r] + w * s.T[r + 1]);
    for (std::size_t j = 0; j < mj.size(); ++j) {
      for (int f = 0; f < NF; ++f) {
        g.A[j].push_back((1 - w) * s.amplitude[mj[j]][r * NF + f] +
                         w * s.amplitude[mj[j]][(r + 1) * NF + f]);
      }
    }
  }
  g.resampled = true;
  std::ostringstream o;
  o << "not sampled by time (spacing " << text_g(dmin) << " to " << text_g(dmax)
    << "; sampled by collisions?): interpolated linearly onto a uniform grid dt = " << text_g(dt)
    << " (the median spacing), " << ng << " points. Interpolation smooths fluctuations faster "
    << "than dt; use [output] every_time for correlation work.";
  g.how = o.str();
  return g;
}

// ---------------------------------------------------------------------------------------------
// Stationary window.

WindowChoice choose_window(const Grid& g, std::size_t N, const ModeAnalysisOptions& opt) {
  WindowChoice w;
  const std::size_t n = g.t.size();
  w.smoothing_samples = std::max<std::size_t>(5, n / 100) | 1u;  // odd
  // Centred moving average (truncated at the ends).
  std::vector<double> pre(n + 1, 0.0), Ts(n);
  for (std::size_t i = 0; i < n; ++i) pre[i + 1] = pre[i] + g.T[i];
  const std::size_t h = w.smoothing_samples / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= h ? i - h : 0, b = std::min(n, i + h + 1);
    Ts[i] = (pre[b] - pre[a]) / static_cast<double>(b - a);
  }
  const std::size_t ref0 = n / 2;
  w.T_reference = mean_of(Ts, ref0, n);
  double var = 0;
  for (std::size_t i = ref0; i < n; ++i) var += (Ts[i] - w.T_reference) * (Ts[i] - w.T_reference);
  var /= static_cast<double>(std::max<std::size_t>(1, n - ref0 - 1));
  // 3 sd of the smoothed T, at least 0.2 % of T (an elastic run conserves T to rounding).
  w.T_band = std::max(3.0 * std::sqrt(var), 0.002 * std::abs(w.T_reference));
  std::ostringstream how;
  std::size_t first = 0, last = n;
  if (opt.window_start) {
    first = static_cast<std::size_t>(
        std::lower_bound(g.t.begin(), g.t.end(), *opt.window_start - 1e-9 * g.dt) - g.t.begin());
    how << "start given (t >= " << text_g(*opt.window_start, 6) << ")";
  } else {
    first = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(Ts[i] - w.T_reference) <= w.T_band) {
        first = i;
        break;
      }
    }
    how << "start: first sample where T, smoothed over " << w.smoothing_samples
        << " samples, enters the band " << text_g(w.T_reference) << " ± " << text_g(w.T_band)
        << " (mean ± max(3 sd, 0.2 %) of the smoothed T over the last half of the stage)";
  }
  if (opt.window_end) {
    last = static_cast<std::size_t>(
        std::upper_bound(g.t.begin(), g.t.end(), *opt.window_end + 1e-9 * g.dt) - g.t.begin());
    how << "; end given (t <= " << text_g(*opt.window_end, 6) << ")";
  } else {
    how << "; end: the end of the stage";
  }
  w.how = how.str();
  if (first >= last || last - first < 16) {
    w.ok = false;
    w.first = std::min(first, n);
    w.last = std::max(w.first, std::min(last, n));
    w.stationarity = "window shorter than 16 samples";
    return w;
  }
  w.ok = true;
  w.first = first;
  w.last = last;
  w.t_start = g.t[first];
  w.t_end = g.t[last - 1];
  w.length = w.t_end - w.t_start + g.dt;
  const std::vector<double> Tw(g.T.begin() + static_cast<std::ptrdiff_t>(first),
                               g.T.begin() + static_cast<std::ptrdiff_t>(last));
  const ob::BlockingResult b = ob::block_average(Tw);
  w.T_mean = b.mean;
  w.T_error = b.std_error;
  w.T_relative_std = b.relative_stddev;
  const double thr = std::max(0.05, 5.0 * std::sqrt(2.0 / (3.0 * static_cast<double>(N))));
  const std::size_t half = Tw.size() / 2;
  const ob::BlockingResult b1 = ob::block_average(std::span<const double>(Tw.data(), half));
  const ob::BlockingResult b2 =
      ob::block_average(std::span<const double>(Tw.data() + half, Tw.size() - half));
  const double se = std::hypot(b1.std_error, b2.std_error);
  const double diff = std::abs(b1.mean - b2.mean);
  const double drift = se > 0 ? diff / se : 0.0;
  const bool steady = w.T_relative_std <= thr;
  // A drift must be significant (4 standard errors) and matter (0.5 % of T).
  const bool no_drift = drift <= 4.0 || diff <= 0.005 * std::abs(w.T_mean);
  w.stationary = steady && no_drift;
  std::ostringstream st;
  st << "relative std of T " << text_g(w.T_relative_std, 3) << (steady ? " <= " : " > ")
     << text_g(thr, 3) << " (max(0.05, 5 sqrt(2/(3N))), the verdict's UNSTEADY_T threshold); "
     << "halves of the window: T = " << text_g(b1.mean) << " and " << text_g(b2.mean) << ", "
     << text_g(drift, 2) << " combined standard errors and " << text_g(100 * diff / w.T_mean, 2)
     << " % apart (drift if > 4 errors and > 0.5 %: " << (no_drift ? "no" : "YES") << ")";
  w.stationarity = st.str();
  return w;
}

}  // namespace granshear::analysis::detail
