// modes.json and the reproduction's modes block (mode_analysis.hpp). Each result type has its
// to_json; JSON has no NaN or infinity, and nlohmann writes a non-finite number as null, which is
// what the readers (python/granshear/modes_plots.py, modes_report.py) take for "none".
#include <algorithm>
#include <complex>
#include <nlohmann/json.hpp>

#include "analysis/mode_analysis_internal.hpp"

// {"re": ..., "im": ...} for every complex number of the analysis.
template <>
struct nlohmann::adl_serializer<std::complex<double>> {
  template <class Json>
  static void to_json(Json& j, const std::complex<double>& z) {
    j = Json{{"re", z.real()}, {"im", z.imag()}};
  }
};

// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE for ordered_json (keys in member order): nlohmann 3.11.2's
// own macro writes only nlohmann::json, whose keys are sorted.
#define GRANSHEAR_ORDERED_JSON_FIELDS(Type, ...)                                       \
  void to_json(nlohmann::ordered_json& nlohmann_json_j, const Type& nlohmann_json_t) { \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(NLOHMANN_JSON_TO, __VA_ARGS__))           \
  }

namespace granshear::analysis {

using json = nlohmann::ordered_json;

// Found by argument-dependent lookup from nlohmann's conversions (json j = fit;).
void to_json(json& j, const WindowChoice& w);
void to_json(json& j, const TheoryState& t);
void to_json(json& j, const BranchFit& b);
void to_json(json& j, const GrowthComparison& g);
void to_json(json& j, const GeneratorEstimate& g);

namespace {

using detail::cd;
using detail::F_UZ;
using detail::kFieldNames;
using detail::kNaN;
using detail::NF;

// v where it is defined, else null.
template <class T>
json when(bool defined, const T& v) {
  return defined ? json(v) : json(nullptr);
}

json spectrum_json(const std::vector<std::pair<std::string, cd>>& spectrum) {
  json list = json::array();
  for (const auto& e : spectrum) {
    list.push_back({{"branch", e.first}, {"re", e.second.real()}, {"im", e.second.imag()}});
  }
  return list;
}

cd heat_eigenvalue(const std::vector<std::pair<std::string, cd>>& spectrum) {
  cd heat(kNaN, kNaN);
  for (const auto& e : spectrum) {
    if (e.first == "heat") heat = e.second;
  }
  return heat;
}

std::vector<std::string> field_names(const std::vector<int>& fields) {
  std::vector<std::string> names;
  for (int f : fields) names.push_back(kFieldNames[f]);
  return names;
}

// A departure with its k and the heat eigenvalue (the leading longitudinal root) next to it.
json departure_json(const ModeResult& mr, const GrowthComparison& g) {
  json j = g;
  j["k"] = mr.k;
  j["heat_eigenvalue"] = heat_eigenvalue(mr.spectrum);
  return j;
}

json first_departure_json(const ModeAnalysis& a) {
  if (!a.first_departure) return nullptr;
  const ModeResult& mr = a.modes[a.first_departure->first];
  json j = departure_json(mr, mr.growth[a.first_departure->second]);
  // Only when the spectrum was computed (no theory: no heat eigenvalue at all).
  if (mr.spectrum.empty()) j.erase("heat_eigenvalue");
  return j;
}

json lift_up_json(const LiftUpResponse& r, bool with_series) {
  json j = {{"ok", r.ok},
            {"note", r.note},
            {"slope", when(r.ok, r.slope)},
            {"slope_error", when(r.ok, r.slope_error)},
            {"slope_theory", r.slope_theory},
            {"fit_first", r.fit_first},
            {"fit_last", r.fit_last}};
  if (with_series && r.ok) {
    j["t"] = r.t;
    j["R"] = r.R;
    j["R_error"] = r.R_error;
  }
  return j;
}

json agreement_json(const ModeResult& mr) {
  json list = json::array();
  for (std::size_t q = 0; q < mr.agreement.size(); ++q) {
    const ElementAgreement& e = mr.agreement[q];
    list.push_back({{"a", kFieldNames[e.a]},
                    {"b", kFieldNames[e.b]},
                    {"part", e.imaginary ? "im" : "re"},
                    {"rms_z", e.rms_z},
                    {"rms_z_balance", mr.agreement_balance[q].rms_z},
                    {"forbidden_rms_z", e.forbidden_rms_z},
                    {"lags", e.lags}});
  }
  return list;
}

// Every element of C(t) with the theory's three predictions, as series over the lags.
json correlation_json(const ModeResult& mr, double lag_first, double dt) {
  const observables::TimeCorrelation& C = mr.C;
  std::vector<double> lags;
  for (std::size_t l = 0; l < C.n_lags; ++l) lags.push_back(C.time(l));
  json elements = json::array();
  for (int x = 0; x < NF; ++x) {
    for (int y = 0; y < NF; ++y) {
      std::vector<double> re, im, er, ei, pr, pi, pe, pbr, pbi, p0r, p0i;
      for (std::size_t l = 0; l < C.n_lags; ++l) {
        const std::size_t i = C.index(l, x, y);
        // G(t - t0) C(t0) exists from t0 on (null before).
        const bool anchored = C.time(l) >= lag_first - 1e-9 * dt && mr.predicted_t0[i] != cd(0, 0);
        p0r.push_back(anchored ? mr.predicted_t0[i].real() : kNaN);
        p0i.push_back(anchored ? mr.predicted_t0[i].imag() : kNaN);
        re.push_back(C.value[i].real());
        im.push_back(C.value[i].imag());
        er.push_back(C.err_re[i]);
        ei.push_back(C.err_im[i]);
        pr.push_back(mr.predicted[i].real());
        pi.push_back(mr.predicted[i].imag());
        pbr.push_back(mr.predicted_balance[i].real());
        pbi.push_back(mr.predicted_balance[i].imag());
        pe.push_back(mr.predicted_error[i]);
      }
      elements.push_back({{"a", kFieldNames[x]},
                          {"b", kFieldNames[y]},
                          {"part", ((x == F_UZ) != (y == F_UZ)) ? "im" : "re"},
                          {"re", re},
                          {"im", im},
                          {"err_re", er},
                          {"err_im", ei},
                          {"theory_re", pr},
                          {"theory_im", pi},
                          {"theory_err", pe},
                          {"theory_balance_re", pbr},
                          {"theory_balance_im", pbi},
                          {"theory_t0_re", p0r},
                          {"theory_t0_im", p0i}});
    }
  }
  return {{"lags", lags},
          {"fields", std::vector<std::string>(kFieldNames, kFieldNames + NF)},
          {"window_first", C.first},
          {"window_last", C.last},
          {"elements", elements}};
}

json mode_json(const ModeResult& mr, double lag_first, double dt) {
  json j = {{"m", mr.m},
            {"k", mr.k},
            {"correlations", mr.correlations},
            {"correlation_note", mr.correlation_note},
            {"spectrum", spectrum_json(mr.spectrum)},
            {"spectrum_balance", spectrum_json(mr.spectrum_balance)},
            {"transient",
             {{"lift_up_gain", mr.lift_up_gain},
              {"lift_up_time", mr.lift_up_time},
              {"bounded", mr.gain_bounded},
              {"max_gain", when(mr.gain_bounded, mr.max_gain)},
              {"time_of_max", when(mr.gain_bounded, mr.time_of_max)}}},
            {"projector_condition", mr.projector_condition},
            {"branches", mr.branches},
            {"shear_generator", mr.shear_generator},
            {"longitudinal_generator", mr.longitudinal_generator},
            {"lift_up_response", lift_up_json(mr.lift_up, true)},
            {"growth", mr.growth}};
  if (mr.correlations) {
    j["agreement"] = agreement_json(mr);
    j["correlation"] = correlation_json(mr, lag_first, dt);
  }
  return j;
}

// The raw series of the stage, decimated to at most ~3000 points, for the growth plots.
json series_json(const ModeAnalysis& a) {
  const std::size_t n = a.series_time.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + 2999) / 3000);
  std::vector<double> t, T;
  for (std::size_t i = 0; i < n; i += stride) {
    t.push_back(a.series_time[i]);
    T.push_back(a.series_T[i]);
  }
  json modes = json::array();
  for (std::size_t q = 0; q < a.series_amp.size(); ++q) {
    json e;
    e["m"] = a.modes[q].m;
    for (int f = 0; f < NF; ++f) {
      std::vector<double> amp, fl;
      for (std::size_t i = 0; i < n; i += stride) {
        amp.push_back(a.series_amp[q][i * NF + static_cast<std::size_t>(f)]);
        fl.push_back(a.series_floor[q][i * NF + static_cast<std::size_t>(f)]);
      }
      e[std::string("amp_") + kFieldNames[f]] = amp;
      e[std::string("floor_") + kFieldNames[f]] = fl;
    }
    modes.push_back(e);
  }
  return {{"stride", stride}, {"time", t}, {"T", T}, {"modes", modes}};
}

}  // namespace

GRANSHEAR_ORDERED_JSON_FIELDS(WindowChoice, ok, first, last, t_start, t_end, length, how, T_mean,
                              T_error, T_relative_std, T_reference, T_band, smoothing_samples,
                              stationary, stationarity)

GRANSHEAR_ORDERED_JSON_FIELDS(TheoryState, ok, error, state, T, shear_rate, shear_rate_balance,
                              T_balance, heating_imbalance, heating_imbalance_relative, nu,
                              collision_frequency, lag_first)

// Measured values only where the fit worked; the ratios to the theory where it is not zero.
void to_json(json& j, const BranchFit& b) {
  j = {{"branch", b.branch},
       {"method", b.method},
       {"eigenvalue", b.eigenvalue},
       {"eigenvalue_balance", b.eigenvalue_balance},
       {"theory_gamma", b.theory_gamma},
       {"theory_omega", b.theory_omega},
       {"resolved", b.resolved},
       {"ok", b.ok},
       {"gamma", when(b.ok, b.gamma)},
       {"gamma_error", when(b.ok, b.gamma_error)},
       {"omega", when(b.ok, b.omega)},
       {"omega_error", when(b.ok, b.omega_error)},
       {"gamma_ratio", b.ok && b.theory_gamma != 0 ? json(b.gamma / b.theory_gamma) : json()},
       {"omega_ratio", b.ok && b.theory_omega != 0 ? json(b.omega / b.theory_omega) : json()},
       {"lag_first", b.lag_first},
       {"lag_last", b.lag_last},
       {"chi2_reduced", when(b.ok, b.chi2_reduced)},
       {"note", b.note}};
}

void to_json(json& j, const GrowthComparison& g) {
  const bool dep = g.departure.has_value(), fit = g.fit.ok, split = g.fit.split,
             after = g.fit.after_ok;
  j = {{"m", g.m},
       {"field", g.field},
       {"departs", dep},
       {"departure_time", when(dep, g.departure_time)},
       {"departure_collisions", when(dep, g.departure_collisions)},
       {"growth_fit", fit ? std::string("ok") : g.fit.reason},
       {"rate", when(fit, g.fit.rate)},
       {"rate_error", when(fit, g.fit.rate_error)},
       {"fit_first", when(fit, g.fit.first)},
       {"fit_last", when(fit, g.fit.last)},
       {"fit_intercept", when(fit, g.fit.intercept)},
       {"fit_t_first", when(fit, g.fit_t_first)},
       {"fit_t_last", when(fit, g.fit_t_last)},
       {"episode_end_time", when(dep, g.episode_end_time)},
       // Plateau split (observables/mode_growth.hpp): the window was cut where the rise levelled
       // off; the later growth, when long enough, is fitted separately.
       {"plateau_split", split},
       {"plateau_time", when(split, g.plateau_time)},
       {"growth_resumes_time", when(split, g.growth_resumes_time)},
       {"after_plateau_rate", when(after, g.fit.after_rate)},
       {"after_plateau_rate_error", when(after, g.fit.after_rate_error)},
       {"after_plateau_t_first", when(after, g.after_t_first)},
       {"after_plateau_t_last", when(after, g.after_t_last)},
       {"T_fit", g.T_fit},
       {"theory_branch", g.theory_branch},
       {"theory_eigenvalue", g.theory_eigenvalue},
       {"theory_eigenvalue_balance", g.theory_eigenvalue_balance},
       {"lift_up_gain", g.lift_up_gain},
       {"lift_up_time", g.lift_up_time},
       {"gain_bounded", g.gain_bounded},
       {"max_gain", when(g.gain_bounded, g.max_gain)},
       {"time_of_max", when(g.gain_bounded, g.time_of_max)}};
}

// K element by element and its eigenvalues, each measured (when available) next to the theory.
void to_json(json& j, const GeneratorEstimate& g) {
  const std::size_t d = g.fields.size();
  json K = json::array();
  for (std::size_t i = 0; i < d * d && i < g.K_theory.size(); ++i) {
    json e = {{"a", kFieldNames[g.fields[i / d]]},
              {"b", kFieldNames[g.fields[i % d]]},
              {"theory", g.K_theory[i]}};
    if (g.ok) {
      e["measured"] = g.K[i];
      e["error_re"] = g.K_err_re[i];
      e["error_im"] = g.K_err_im[i];
    }
    K.push_back(e);
  }
  json eigenvalues = json::array();
  for (std::size_t i = 0; i < g.eigenvalues_theory.size(); ++i) {
    json e = {{"label", i < g.eigen_label.size() ? g.eigen_label[i] : ""},
              {"theory", g.eigenvalues_theory[i]}};
    if (g.ok) {
      e["measured"] = g.eigenvalues[i];
      e["error_re"] = g.eig_err_re[i];
      e["error_im"] = g.eig_err_im[i];
    }
    eigenvalues.push_back(e);
  }
  j = {{"block", g.block}, {"fields", field_names(g.fields)},
       {"ok", g.ok},       {"t0", g.t0},
       {"t", g.t},         {"note", g.note},
       {"K", K},           {"eigenvalues", eigenvalues}};
}

json to_json(const ModeAnalysis& a) {
  json modes = json::array();
  for (const ModeResult& mr : a.modes) modes.push_back(mode_json(mr, a.theory.lag_first, a.dt));
  return {{"name", a.name},
          {"dir", a.dir.string()},
          {"N", a.N},
          {"box", a.box},
          {"density", a.density},
          {"alpha", a.alpha},
          {"shear_rate", a.shear_rate},
          {"stage", a.stage},
          {"stage_name", a.stage_name},
          {"samples", a.samples},
          {"grid_samples", a.grid_samples},
          {"dt", a.dt},
          {"resampled", a.resampled},
          {"sampling", a.sampling},
          {"window", a.window},
          {"theory", a.theory},
          {"notes", a.notes},
          {"first_departure", first_departure_json(a)},
          {"modes", modes},
          {"series", series_json(a)}};
}

json modes_summary_json(const ModeAnalysis& a) {
  json j;
  j["window"] = a.window;
  j["theory"] = a.theory;
  j["sampling"] = a.sampling;
  j["first_departure"] = first_departure_json(a);
  // The same restricted to k = 2 pi / L, and per m the first of the longitudinal fields
  // (n, T, u_z: the branch that carries the instability) with the heat eigenvalue next to it.
  j["first_departure_k1"] = nullptr;
  json longitudinal = json::array();
  for (const ModeResult& mr : a.modes) {
    const GrowthComparison* first = nullptr;
    const GrowthComparison* first_l = nullptr;
    for (const GrowthComparison& g : mr.growth) {
      if (!g.departure) continue;
      if (!first || g.departure_time < first->departure_time) first = &g;
      if ((g.field == "n" || g.field == "T" || g.field == "uz") &&
          (!first_l || g.departure_time < first_l->departure_time)) {
        first_l = &g;
      }
    }
    if (mr.m == 1 && first) j["first_departure_k1"] = departure_json(mr, *first);
    longitudinal.push_back({{"m", mr.m},
                            {"k", mr.k},
                            {"first", first_l ? json(*first_l) : json(nullptr)},
                            {"heat_eigenvalue", heat_eigenvalue(mr.spectrum)},
                            {"heat_eigenvalue_balance", heat_eigenvalue(mr.spectrum_balance)}});
  }
  j["longitudinal"] = longitudinal;
  // Every departure, earliest first.
  std::vector<const GrowthComparison*> departures;
  for (const ModeResult& mr : a.modes) {
    for (const GrowthComparison& g : mr.growth) {
      if (g.departure) departures.push_back(&g);
    }
  }
  std::stable_sort(departures.begin(), departures.end(),
                   [](const GrowthComparison* x, const GrowthComparison* y) {
                     return x->departure_time < y->departure_time;
                   });
  json dep = json::array();
  for (const GrowthComparison* g : departures) dep.push_back(*g);
  j["departures"] = dep;
  json branches = json::array();
  for (const ModeResult& mr : a.modes) {
    for (const BranchFit& b : mr.branches) {
      json e = b;
      e.erase("method");
      e["m"] = mr.m;
      e["k"] = mr.k;
      branches.push_back(e);
    }
  }
  j["branches"] = branches;
  json shear = json::array();
  for (const ModeResult& mr : a.modes) {
    shear.push_back({{"m", mr.m},
                     {"k", mr.k},
                     {"shear_generator", mr.shear_generator},
                     {"lift_up_response", lift_up_json(mr.lift_up, false)}});
  }
  j["shear"] = shear;
  j["notes"] = a.notes;
  return j;
}

json reproduce_modes_block(const std::filesystem::path& run_dir) {
  try {
    return modes_summary_json(analyse_modes(run_dir));
  } catch (const std::exception& e) {
    return json{{"error", e.what()}};
  }
}

}  // namespace granshear::analysis
