// Step 5 of the mode analysis (mode_analysis.hpp): per mode and field, the departure from the
// noise floor and the growth rate of the first growth episode, next to the theory's eigenvalue
// and transient gain at the temperature of the growth.
#include <algorithm>
#include <cmath>
#include <span>

#include "analysis/mode_analysis_internal.hpp"
#include "observables/mode_growth.hpp"
#include "theory/propagator.hpp"

namespace granshear::analysis::detail {

namespace {

// The end of the first growth episode: the first sample after the departure where the amplitude,
// smoothed over 5 samples, has fallen below half its running maximum (n if it never does). A
// structure that comes and goes must not be fitted across its cycles; the saturation level of the
// fit is then that of the first episode.
std::size_t first_episode_end(const std::vector<double>& amp, std::size_t departure) {
  const std::size_t n = amp.size();
  double runmax = 0;
  for (std::size_t i = departure; i < n; ++i) {
    const std::size_t a0 = i >= 2 ? i - 2 : 0, a1 = std::min(n, i + 3);
    double sm = 0;
    for (std::size_t j = a0; j < a1; ++j) sm += amp[j];
    sm /= static_cast<double>(a1 - a0);
    runmax = std::max(runmax, sm);
    if (sm < 0.5 * runmax) return i;
  }
  return n;
}

// The theory at the growth's temperature: the eigenvalue of the field's branch (u_x, u_y: the
// shear pair; n, T, u_z: the leading longitudinal root) and the transient gains.
void add_theory(const ModeSeries& s, int f, double k, GrowthComparison& gc) {
  const auto opg = make_op(s.density, gc.T_fit, s.alpha, s.shear_rate);
  const auto opgb = make_balance_op(s.density, gc.T_fit, s.alpha);
  const th::Spectrum sg = th::spectrum(opg, k), sgb = th::spectrum(opgb, k);
  if (f == F_UX || f == F_UY) {
    gc.theory_branch = f == F_UX ? "shear_x" : "shear_y";
    gc.theory_eigenvalue = sg[th::Branch::shear_x].eigenvalue;
    gc.theory_eigenvalue_balance = sgb[th::Branch::shear_x].eigenvalue;
  } else {
    const auto lead = leading_longitudinal(sg);
    gc.theory_branch = branch_label(lead.first);
    gc.theory_eigenvalue = lead.second;
    gc.theory_eigenvalue_balance = leading_longitudinal(sgb).second;
  }
  const th::TransientGain tg = th::transient_gain(opg, k);
  gc.lift_up_gain = tg.lift_up_gain;
  gc.lift_up_time = tg.lift_up_time;
  gc.gain_bounded = tg.bounded;
  gc.max_gain = tg.max_gain;
  gc.time_of_max = tg.time_of_max;
}

}  // namespace

GrowthComparison compare_growth(const ModeSeries& s, std::size_t j, int f, double k,
                                double T_window, bool theory_ok) {
  const std::size_t n = s.samples();
  GrowthComparison gc;
  gc.m = s.m[j];
  gc.field = kFieldNames[f];
  std::vector<double> amp(n), fl(n);
  for (std::size_t i = 0; i < n; ++i) {
    amp[i] = std::abs(s.amplitude[j][i * NF + static_cast<std::size_t>(f)]);
    fl[i] = s.floor[j][i * NF + static_cast<std::size_t>(f)];
  }
  gc.departure = ob::first_departure(amp, fl);
  if (gc.departure) {
    gc.departure_time = s.time[*gc.departure];
    gc.departure_collisions = s.collisions[*gc.departure];
    const std::size_t end = first_episode_end(amp, *gc.departure);
    gc.episode_end_time = end < n ? s.time[end] : s.time.back();
    gc.fit = ob::fit_growth_rate(std::span<const double>(s.time).first(end),
                                 std::span<const double>(amp).first(end),
                                 std::span<const double>(fl).first(end));
  } else {
    gc.fit.reason = "never leaves the noise floor (3 floors for 5 samples)";
  }
  // Theory at the state of the growth: the mean T of the fitted window, else around the
  // departure, else (never departs) the stationary window's.
  gc.T_fit = gc.fit.ok      ? mean_of(s.T, gc.fit.first, gc.fit.last)
             : gc.departure ? mean_of(s.T, *gc.departure >= 2 ? *gc.departure - 2 : 0,
                                      std::min(n, *gc.departure + 3))
                            : T_window;
  if (gc.fit.ok) {
    gc.fit_t_first = s.time[gc.fit.first];
    gc.fit_t_last = s.time[gc.fit.last - 1];
  }
  if (gc.fit.split) {
    gc.plateau_time = s.time[std::min(gc.fit.plateau_first, n - 1)];
    gc.growth_resumes_time = s.time[std::min(gc.fit.plateau_last, n - 1)];
  }
  if (gc.fit.after_ok) {
    gc.after_t_first = s.time[gc.fit.after_first];
    gc.after_t_last = s.time[gc.fit.after_last - 1];
  }
  if (theory_ok) {
    try {
      add_theory(s, f, k, gc);
    } catch (const std::exception&) {
      // No theory at this temperature (outside the coefficients' range): the columns stay empty.
    }
  }
  return gc;
}

}  // namespace granshear::analysis::detail
