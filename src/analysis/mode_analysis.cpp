// The mode analysis (mode_analysis.hpp): the theory state of the window (step 3) and, per mode,
// the theory at k_m, the correlation work over the window (step 4, mode_analysis_correlation.cpp
// and mode_analysis_fit.cpp) and the growth of every field (step 5, mode_analysis_growth.cpp).
#include "analysis/mode_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "analysis/mode_analysis_internal.hpp"
#include "theory/enskog.hpp"
#include "theory/propagator.hpp"
#include "theory/uniform_shear.hpp"

namespace granshear::analysis {

namespace detail {

std::string text_g(double x, int precision) {
  if (!std::isfinite(x)) return "–";
  return fmt::format("{:.{}g}", x, precision);
}

std::string text_f(double x, int decimals) {
  if (!std::isfinite(x)) return "–";
  return fmt::format("{:.{}f}", x, decimals);
}

double mean_of(const std::vector<double>& v, std::size_t a, std::size_t b) {
  if (b <= a) return kNaN;
  double s = 0;
  for (std::size_t i = a; i < b; ++i) s += v[i];
  return s / static_cast<double>(b - a);
}

std::string branch_label(th::Branch b) {
  return std::string(th::branch_name(b));
}

th::LinearizedHydrodynamics make_op(double n, double T, double alpha, double a) {
  return th::LinearizedHydrodynamics(n, T, alpha, a);
}

th::LinearizedHydrodynamics make_balance_op(double n, double T, double alpha) {
  if (alpha >= 1.0) return th::LinearizedHydrodynamics(n, T, 1.0, 0.0);
  return th::LinearizedHydrodynamics(n, T, alpha);
}

std::pair<th::Branch, cd> leading_longitudinal(const th::Spectrum& s) {
  th::Branch best = th::Branch::heat;
  for (th::Branch b : {th::Branch::sound_plus, th::Branch::sound_minus}) {
    if (s[b].eigenvalue.real() > s[best].eigenvalue.real()) best = b;
  }
  return {best, s[best].eigenvalue};
}

bool resolved_by_sampling(cd lambda, double dt) {
  return lambda.real() < 0 && -1.0 / lambda.real() >= 2 * dt &&
         std::abs(lambda.imag()) * dt <= std::numbers::pi / 2;
}

std::vector<cd> components(const std::vector<cd>& A, std::size_t rows,
                           const std::vector<int>& fields) {
  std::vector<cd> out(rows * fields.size());
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t c = 0; c < fields.size(); ++c) {
      out[i * fields.size() + c] = A[i * NF + static_cast<std::size_t>(fields[c])];
    }
  }
  return out;
}

}  // namespace detail

namespace {

using namespace detail;

// Indices into s.m of the modes to analyse (all, or those asked for).
std::vector<std::size_t> selected_modes(const ModeSeries& s, const std::vector<int>& asked) {
  std::vector<std::size_t> mj;
  for (int m : asked.empty() ? s.m : asked) {
    const auto it = std::find(s.m.begin(), s.m.end(), m);
    if (it == s.m.end()) {
      std::string have;
      for (int x : s.m) {
        if (!have.empty()) have += ',';
        have += std::to_string(x);
      }
      throw std::invalid_argument("mode m = " + std::to_string(m) +
                                  " is not in the run (modes stored: " + have + ")");
    }
    mj.push_back(static_cast<std::size_t>(it - s.m.begin()));
  }
  return mj;
}

// Step 3: the theory at the run's density, alpha and shear rate and the temperature T.
TheoryState theory_state(const ModeSeries& s, double T) {
  TheoryState ts;
  ts.state =
      "LinearizedHydrodynamics(n, T = window mean, alpha, a = the run's shear rate); "
      "eigenvalue_balance: the energy-balance state at the same T (a = shear_rate_balance)";
  ts.T = T;
  ts.shear_rate = s.shear_rate;
  try {
    const th::LinearizedHydrodynamics op = make_op(s.density, T, s.alpha, s.shear_rate);
    const th::Coefficients& c = op.coefficients().value;
    ts.nu = op.kinematic_viscosity();
    ts.heating_imbalance = op.heating_imbalance();
    ts.heating_imbalance_relative = c.zeta0 > 0 ? ts.heating_imbalance / (c.zeta0 * T) : kNaN;
    ts.shear_rate_balance =
        s.alpha < 1.0 ? th::energy_balance_shear_rate(s.density, T, s.alpha) : 0.0;
    ts.T_balance = (s.alpha < 1.0 && s.shear_rate != 0.0)
                       ? th::energy_balance_temperature(s.density, s.shear_rate, s.alpha)
                       : kNaN;
    ts.collision_frequency = 4.0 * std::sqrt(std::numbers::pi * T) * s.density * c.chi;
    ts.lag_first = kMeanFreeTimesSkipped / ts.collision_frequency;
    ts.ok = true;
  } catch (const std::exception& e) {
    ts.ok = false;
    ts.error = e.what();
  }
  return ts;
}

// The theory's spectra at k (run state and energy-balance state) and transient gain.
void add_spectra(const th::Spectrum& sp, const th::Spectrum& spb,
                 const th::LinearizedHydrodynamics& op, ModeResult& mr) {
  for (th::Branch b : th::kAllBranches) {
    mr.spectrum.emplace_back(branch_label(b), sp[b].eigenvalue);
    mr.spectrum_balance.emplace_back(branch_label(b), spb[b].eigenvalue);
  }
  const th::TransientGain tg = th::transient_gain(op, mr.k);
  mr.lift_up_gain = tg.lift_up_gain;
  mr.lift_up_time = tg.lift_up_time;
  mr.gain_bounded = tg.bounded;
  mr.max_gain = tg.max_gain;
  mr.time_of_max = tg.time_of_max;
}

// Step 4 for one mode: correlations over the window, fits, generators, lift-up response.
void correlation_work(const ModeContext& c, ModeResult& mr) {
  const std::size_t lags = correlation_lag_count(c, mr.correlation_note);
  if (lags == 0) return;
  mr.correlations = true;
  const std::size_t lag_first = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(c.theory.lag_first / c.dt - 1e-9)));
  correlate_with_theory(c, lags, lag_first, mr);
  fit_branches(c, lag_first, mr);
  anchored_prediction(c, lag_first, mr);
  measure_generators(c, lag_first, mr);
}

ModeResult analyse_mode(const ModeSeries& s, const Grid& g, std::size_t q, std::size_t j,
                        const ModeAnalysis& out, const ModeAnalysisOptions& opt) {
  const TheoryState& ts = out.theory;
  ModeResult mr;
  mr.m = s.m[j];
  mr.k = 2.0 * std::numbers::pi * mr.m / s.box;
  std::optional<th::LinearizedHydrodynamics> op, opb;
  std::optional<th::Spectrum> sp, spb;
  if (ts.ok) {
    op.emplace(make_op(s.density, ts.T, s.alpha, s.shear_rate));
    opb.emplace(make_balance_op(s.density, ts.T, s.alpha));
    sp.emplace(th::spectrum(*op, mr.k));
    spb.emplace(th::spectrum(*opb, mr.k));
    add_spectra(*sp, *spb, *op, mr);
  }
  if (opt.correlations && out.window.ok && ts.ok) {
    const ModeContext c{g.A[q], g.t.size(), out.window,   opt.jackknife_blocks,
                        g.dt,   mr.k,       s.shear_rate, ts,
                        *op,    *opb,       *sp,          *spb};
    correlation_work(c, mr);
  } else if (!opt.correlations) {
    mr.correlation_note = "correlations not computed (growth only)";
  } else {
    mr.correlation_note = "no correlations: no usable window or no theory";
  }
  for (int f = 0; f < NF; ++f) mr.growth.push_back(compare_growth(s, j, f, mr.k, ts.T, ts.ok));
  return mr;
}

// The first (m, field) to leave its noise floor: earliest departure; ties: lower m, then the
// field order.
std::optional<std::pair<std::size_t, std::size_t>> first_departure(
    const std::vector<ModeResult>& modes) {
  std::optional<std::pair<std::size_t, std::size_t>> first;
  for (std::size_t q = 0; q < modes.size(); ++q) {
    for (std::size_t f = 0; f < modes[q].growth.size(); ++f) {
      const GrowthComparison& gc = modes[q].growth[f];
      if (!gc.departure) continue;
      if (!first || gc.departure_time < modes[first->first].growth[first->second].departure_time) {
        first = std::make_pair(q, f);
      }
    }
  }
  return first;
}

}  // namespace

ModeAnalysis analyse_modes(const ModeSeries& s, const ModeAnalysisOptions& opt) {
  if (s.samples() < 16) throw std::invalid_argument("mode analysis: fewer than 16 samples");
  ModeAnalysis out;
  out.name = s.name;
  out.N = s.N;
  out.box = s.box;
  out.density = s.density;
  out.alpha = s.alpha;
  out.shear_rate = s.shear_rate;
  out.stage = s.stage;
  out.stage_name = s.stage_name;
  out.samples = s.samples();
  const std::vector<std::size_t> mj = selected_modes(s, opt.m);

  const Grid g = uniform_grid(s, mj);
  out.dt = g.dt;
  out.resampled = g.resampled;
  out.sampling = g.how;
  out.grid_samples = g.t.size();
  out.window = choose_window(g, s.N, opt);
  const WindowChoice& w = out.window;
  if (!w.ok) out.notes.push_back("no usable stationary window: " + w.stationarity);
  if (w.ok && !w.stationary) {
    out.notes.push_back(
        "the window is NOT stationary (" + w.stationarity +
        "): correlations are averages over a changing state and the comparison with the linear "
        "theory about a steady state is not meaningful; see the growth section");
  }
  out.theory = theory_state(s, w.ok ? w.T_mean : mean_of(s.T, 0, s.T.size()));
  if (!out.theory.ok) out.notes.push_back("theory not available: " + out.theory.error);

  for (std::size_t q = 0; q < mj.size(); ++q) {
    out.modes.push_back(analyse_mode(s, g, q, mj[q], out, opt));
  }
  // The raw series of the stage, for the plots.
  out.series_time = s.time;
  out.series_T = s.T;
  for (std::size_t j : mj) {
    std::vector<double> amp(s.samples() * NF);
    for (std::size_t i = 0; i < amp.size(); ++i) amp[i] = std::abs(s.amplitude[j][i]);
    out.series_amp.push_back(std::move(amp));
    out.series_floor.push_back(s.floor[j]);
  }
  out.first_departure = first_departure(out.modes);
  if (g.resampled) out.notes.push_back(g.how);
  return out;
}

ModeAnalysis analyse_modes(const std::filesystem::path& run_dir,
                           const ModeAnalysisOptions& options) {
  ModeAnalysis a = analyse_modes(read_mode_series(run_dir), options);
  a.dir = run_dir;
  return a;
}

}  // namespace granshear::analysis
