#include "simulation/summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/hard_sphere_phases.hpp"
#include "granshear/version.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "io/number_format.hpp"
#include "observables/blocking.hpp"
#include "observables/pressure.hpp"
#include "observables/verdict.hpp"
#include "theory/enskog.hpp"

namespace granshear::simulation {

namespace {

using json = nlohmann::ordered_json;

// Why a blocking error is flagged (docs/output-formats.md, "Summary").
constexpr const char* kErrorNote =
    "not converged: the blocking analysis found no plateau with at least 16 blocks -- the "
    "window is too short for the series' correlation time (or the series drifts) -- so the "
    "error is the largest block error available, a lower bound";

json number(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json stat(const std::vector<double>& x) {
  std::vector<double> finite;
  finite.reserve(x.size());
  for (double v : x) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  json j;
  if (finite.empty()) {
    j["mean"] = nullptr;
    j["error"] = nullptr;
    j["samples"] = 0;
    return j;
  }
  const observables::BlockingResult b = observables::block_average(finite);
  j["mean"] = number(b.mean);
  j["error"] = number(finite.size() >= 2 ? b.std_error : NAN);
  j["relative_std"] = number(b.relative_stddev);
  j["samples"] = finite.size();
  j["error_converged"] = b.converged;
  if (!b.converged) j["error_note"] = kErrorNote;
  return j;
}

// Numbers in sentences (reasons, warnings): six significant digits.
std::string g(double x) {
  return fmt::format("{:.6g}", x);
}

// "k of n samples = p%; the limit is 10%"
std::string count_text(double fraction, std::size_t n) {
  const auto k = static_cast<std::size_t>(std::llround(fraction * static_cast<double>(n)));
  return std::to_string(k) + " of " + std::to_string(n) + " window samples (" + g(100 * fraction) +
         "%; the limit is " + g(100 * observables::kSustainedFraction) + "%)";
}

json order_json(const StageOrder& o) {
  json j;
  j["quantity"] =
      "FCC Bragg amplitude |(1/N) sum exp(i G.r)|, max over G = (2 pi M / L)(+-1, +-1, 1)";
  j["collisions"] = o.collisions;
  j["cells"] = o.order.cells;
  j["amplitude"] = number(o.order.amplitude);
  j["amplitudes"] = json::array();
  for (double a : o.order.amplitudes) j["amplitudes"].push_back(number(a));
  j["fluid_level"] = number(o.order.fluid_level);
  j["threshold"] = number(o.order.threshold);
  j["crystalline"] = o.order.crystalline;
  return j;
}

}  // namespace

void record_stage_order(std::vector<StageOrder>& orders, std::size_t stage, const Snapshot& s) {
  std::erase_if(orders, [&](const StageOrder& o) { return o.stage == stage; });
  orders.push_back({stage, s.collisions, observables::fcc_bragg_order(s)});
}

void record_stage_order(std::vector<StageOrder>& orders, std::size_t stage,
                        std::uint64_t collisions, std::size_t grains, const SnapshotPieces& each) {
  const observables::BraggOrder order = observables::fcc_bragg_order(grains, each);
  std::erase_if(orders, [&](const StageOrder& o) { return o.stage == stage; });
  orders.push_back({stage, collisions, order});
}

void print_stage_warnings(const std::filesystem::path& dir, std::size_t stage) {
  for (const std::string& w : stage_warnings(io::read_json(dir / "summary.json"), stage)) {
    fmt::print(stderr, "warning: {}\n", w);
  }
}

std::string serialize_stage_orders(const std::vector<StageOrder>& orders) {
  json a = json::array();
  for (const StageOrder& o : orders) {
    json j = order_json(o);
    j["stage"] = o.stage;
    j["N"] = o.order.N;
    a.push_back(j);
  }
  return a.dump();
}

std::vector<StageOrder> parse_stage_orders(const std::string& text) {
  std::vector<StageOrder> out;
  try {
    for (const json& j : json::parse(text)) {
      StageOrder o;
      o.stage = j.at("stage").get<std::size_t>();
      o.collisions = j.at("collisions").get<std::uint64_t>();
      o.order.N = j.at("N").get<std::size_t>();
      o.order.cells = j.at("cells").get<int>();
      auto num = [](const json& x) { return x.is_null() ? NAN : x.get<double>(); };
      o.order.amplitude = num(j.at("amplitude"));
      for (int k = 0; k < 4; ++k) o.order.amplitudes[k] = num(j.at("amplitudes").at(k));
      o.order.fluid_level = num(j.at("fluid_level"));
      o.order.threshold = num(j.at("threshold"));
      o.order.crystalline = j.at("crystalline").get<bool>();
      out.push_back(o);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("checkpoint section 'stage_orders' is not valid: ") +
                             e.what());
  }
  return out;
}

Steadiness judge_steadiness(std::size_t N, std::span<const double> T,
                            std::span<const double> ux_thermal, std::span<const double> density,
                            std::span<const double> temperature, int dimension) {
  Steadiness st;
  if (T.size() < kSteadyMinSamples) {
    st.reasons.push_back("too few samples to judge: " + std::to_string(T.size()) +
                         " in the averaging window, at least " + std::to_string(kSteadyMinSamples) +
                         " needed");
    return st;
  }
  const observables::StabilityVerdict v =
      observables::stability_verdict({N, T, ux_thermal, density, temperature, dimension});
  if (v.unsteady_T) {
    st.reasons.push_back("T fluctuates: relative std over the window " + g(v.T_relative_std) +
                         " > " + g(v.T_relative_std_bound) + " (max(0.05, 5 sqrt(2/(" +
                         std::to_string(dimension) + "N))))");
  }
  // The mode analysis's drift test: the window's halves.
  const std::size_t half = T.size() / 2;
  const observables::BlockingResult b1 = observables::block_average(T.subspan(0, half));
  const observables::BlockingResult b2 = observables::block_average(T.subspan(half));
  const double se = std::hypot(b1.std_error, b2.std_error);
  const double diff = std::abs(b1.mean - b2.mean);
  const double drift = se > 0 ? diff / se : (diff > 0 ? INFINITY : 0.0);
  if (drift > 4.0 && diff > 0.005 * std::abs(v.T_mean)) {
    st.reasons.push_back("T drifts: T = " + g(b1.mean) + " and " + g(b2.mean) +
                         " in the halves of the window, " + g(100 * diff / std::abs(v.T_mean)) +
                         "% and " + g(drift) +
                         " combined standard errors apart (limits 0.5% and 4 errors)");
  }
  if (v.flow_structure) {
    st.reasons.push_back("the flow is not uniform: |u_x(k1)|/sqrt(T) > " +
                         g(observables::kUxThermalThreshold) + " in " +
                         count_text(v.ux_fraction_above, v.ux_samples) + ", max " + g(v.ux_max) +
                         " = " + g(v.ux_max / v.ux_floor) + " noise floors");
  }
  if (v.density_structure) {
    st.reasons.push_back("density structure: |n(k1)|/n > " + g(v.density_threshold) + " (" +
                         g(observables::kModeFloorMultiple) + " noise floors) in " +
                         count_text(v.density_fraction_above, v.density_samples) + ", max " +
                         g(v.density_max));
  }
  if (v.temperature_structure) {
    st.reasons.push_back("temperature structure: |T(k1)|/T > " + g(v.temperature_threshold) + " (" +
                         g(observables::kModeFloorMultiple) + " noise floors) in " +
                         count_text(v.temperature_fraction_above, v.temperature_samples) +
                         ", max " + g(v.temperature_max));
  }
  st.steady = st.reasons.empty();
  return st;
}

std::vector<std::string> stage_warnings(const nlohmann::ordered_json& summary, std::size_t stage) {
  std::vector<std::string> out;
  if (!summary.contains("stages") || stage >= summary["stages"].size()) return out;
  const json& js = summary["stages"][stage];
  const std::string name =
      "stage " + std::to_string(stage) + " '" + js.value("name", std::string()) + "'";
  if (js.contains("steady") && js["steady"].is_boolean() && !js["steady"].get<bool>()) {
    std::string w = name + " is not a steady " +
                    std::string(js.value("shear_rate", 0.0) != 0 ? "uniform shear" : "state") + ":";
    for (const json& r : js.value("reasons", json::array())) w += " " + r.get<std::string>() + ";";
    w.back() = '.';
    if (js.value("shear_rate", 0.0) != 0) {
      w += " Its means (eta*, N1, T, ...) in summary.json are not steady-state rheology "
           "(\"rheology_valid\": false).";
    }
    out.push_back(w);
  }
  if (js.contains("order_parameter") && js["order_parameter"].value("crystalline", false)) {
    const json& o = js["order_parameter"];
    std::string w = name + " ended as a crystal: FCC Bragg amplitude " +
                    g(o.value("amplitude", 0.0)) + " > " + g(o.value("threshold", 0.0)) +
                    " (a fluid gives ~1/sqrt(N) = " + g(o.value("fluid_level", 0.0)) +
                    "): the lattice did not melt";
    const std::string f = freezing_warning(summary.value("density", 0.0));
    w += f.empty() ? " (lengthen the melting stage)." : "; the " + f + ".";
    out.push_back(w);
  }
  return out;
}

namespace {
// summary.json's "mixture" block: the packing fraction and, per species label, the count,
// diameter and mass (a continuous distribution: the range and means of the diameters).
json mixture_json(const MixtureGrainsInfo& g, double box) {
  json m;
  double volume = 0;
  for (double d : g.diameter) volume += M_PI / 6.0 * d * d * d;
  m["packing_fraction"] = volume / (box * box * box);
  std::vector<std::int32_t> labels;
  for (std::int32_t k : g.species) {
    if (k >= 0) labels.push_back(k);
  }
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  if (labels.empty()) {
    const auto [lo, hi] = std::minmax_element(g.diameter.begin(), g.diameter.end());
    double sd = 0, sm = 0;
    for (std::size_t i = 0; i < g.diameter.size(); ++i) {
      sd += g.diameter[i];
      sm += g.mass[i];
    }
    const double n = static_cast<double>(g.diameter.size());
    m["species"] = json::array();
    m["diameter_min"] = *lo;
    m["diameter_max"] = *hi;
    m["diameter_mean"] = sd / n;
    m["mass_mean"] = sm / n;
    return m;
  }
  json species = json::array();
  for (std::int32_t k : labels) {
    std::size_t count = 0;
    double d = 0, mass = 0;
    for (std::size_t i = 0; i < g.species.size(); ++i) {
      if (g.species[i] != k) continue;
      ++count;
      d = g.diameter[i];
      mass = g.mass[i];
    }
    json e;
    e["name"] = fmt::format("S{}", k);
    e["count"] = count;
    e["diameter"] = d;
    e["mass"] = mass;
    species.push_back(e);
  }
  m["species"] = species;
  return m;
}
}  // namespace

void write_summary_json(const std::filesystem::path& dir, const io::RunConfig& cfg,
                        std::size_t n_particles, double box, const std::vector<StageOrder>& orders,
                        const MixtureGrainsInfo* mixture, const char* engine) {
  const io::CsvTable table = io::read_csv(dir / "timeseries.csv");
  // Disks (system.dimension = 2): number density per area, N / L^2.
  const double density =
      static_cast<double>(n_particles) / (cfg.system.dimension == 2 ? box * box : box * box * box);
  auto col = [&](const char* name) { return table.column_as_double(name); };
  const std::vector<double> stage = col("stage"), collisions = col("collisions"),
                            time = col("time"), T = col("T");
  const char* const kSeries[] = {"T",
                                 "T_local",
                                 "Z",
                                 "Txx",
                                 "Tyy",
                                 "Tzz",
                                 "Txy",
                                 "Txz",
                                 "Tyz",
                                 "Pxx",
                                 "Pyy",
                                 "Pzz",
                                 "Pxy",
                                 "Pxz",
                                 "Pyz",
                                 "collision_rate",
                                 "dissipation_rate"};
  json out;
  out["version"] = std::string(kVersion) + " (" + kGitDescribe + ")";
  out["seed"] = cfg.system.seed;
  out["N"] = n_particles;
  if (cfg.system.dimension != 3) out["dimension"] = cfg.system.dimension;
  out["density"] = density;
  out["box"] = box;
  if (engine != nullptr) out["engine"] = engine;  // "cells" or "shells" (the event engine)
  const bool mix = mixture != nullptr && !mixture->diameter.empty();
  // Mixtures: the species temperatures T_S<k> of timeseries.csv (none for a continuous
  // distribution).
  std::vector<std::string> species_columns;
  if (mix) {
    out["model"] = "mixture";
    out["mixture"] = mixture_json(*mixture, box);
    for (const std::string& c : table.columns) {
      if (c.rfind("T_S", 0) == 0) species_columns.push_back(c);
    }
  }
  out["averaging"] =
      "block averages (Flyvbjerg-Petersen) over each stage's samples after the first " +
      std::to_string(static_cast<int>(100 * kSummarySkipFraction)) +
      " % (transient); error = standard error of the mean";
  json stages = json::array();
  for (std::size_t s = 0; s < cfg.stages.size(); ++s) {
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < stage.size(); ++r) {
      if (static_cast<std::size_t>(stage[r]) == s) rows.push_back(r);
    }
    json js;
    js["index"] = s;
    json order = nullptr;
    for (const StageOrder& o : orders) {
      if (o.stage == s) order = order_json(o);
    }
    js["name"] = cfg.stages[s].name;
    js["alpha"] = cfg.stages[s].alpha;
    js["tc"] = cfg.stages[s].tc;
    if (cfg.system.rough()) js["beta"] = cfg.stages[s].beta;
    js["samples"] = rows.size();
    if (rows.empty()) {
      js["complete"] = false;
      if (!order.is_null()) js["order_parameter"] = order;
      stages.push_back(js);
      continue;
    }
    const std::vector<double> shear = col("shear_rate");
    js["shear_rate"] = shear[rows.back()];
    js["shear_rate_from"] = cfg.stages[s].shear_rate.energy_balance ? "energy-balance" : "config";
    js["first_collisions"] =
        static_cast<std::uint64_t>(collisions[rows.front()]);  // an integer, written as one
    js["last_collisions"] = static_cast<std::uint64_t>(collisions[rows.back()]);
    js["first_time"] = time[rows.front()];
    js["last_time"] = time[rows.back()];
    const std::size_t skip = static_cast<std::size_t>(kSummarySkipFraction * rows.size());
    const std::vector<std::size_t> window(rows.begin() + skip, rows.end());
    js["window_first_collisions"] = static_cast<std::uint64_t>(collisions[window.front()]);
    auto series = [&](const std::vector<double>& c) {
      std::vector<double> v;
      for (std::size_t r : window) v.push_back(c[r]);
      return v;
    };
    for (const char* name : kSeries) js[name] = stat(series(col(name)));
    if (cfg.system.rough()) {
      // Rough spheres: the rotational temperature and its ratio to T (translational), sample
      // by sample (docs/output-formats.md, "Summary").
      const std::vector<double> trot = col("T_rot");
      std::vector<double> ratio;
      for (std::size_t r : window) ratio.push_back(trot[r] / T[r]);
      js["T_rot"] = stat(series(trot));
      js["T_rot_over_T"] = stat(ratio);
    }
    for (const std::string& c : species_columns) {
      // Mixtures: each species' temperature and its ratio to the mixture's T, sample by sample
      // (docs/output-formats.md, "Summary").
      const std::vector<double> ts = col(c.c_str());
      std::vector<double> ratio;
      for (std::size_t r : window) ratio.push_back(ts[r] / T[r]);
      js[c] = stat(series(ts));
      js[fmt::format("{}_over_T", c)] = stat(ratio);
    }
    // Reduced quantities per sample, then averaged: a* = a / nu0(T), eta* = -P_xy / (eta0(T) a),
    // and the normal stress differences in units of n T.
    const double a = shear[rows.back()];
    const std::vector<double> pxy = col("Pxy"), pxx = col("Pxx"), pyy = col("Pyy"),
                              pzz = col("Pzz");
    std::vector<double> a_star, eta_star, n1, n2, t_over_a2;
    // Disks (d = 2): the 2-D reference scales eta0 = sqrt(T / pi) / 2, nu0 = n T / eta0, and no
    // second normal stress difference (there is no z).
    const bool disks = cfg.system.dimension == 2;
    for (std::size_t r : window) {
      if (disks) {
        const double e0 = theory::eta0(T[r], 2);
        a_star.push_back(a / (density * T[r] / e0));
        eta_star.push_back(a != 0 ? -pxy[r] / (e0 * a) : NAN);
        n1.push_back((pxx[r] - pyy[r]) / (density * T[r]));
        n2.push_back(NAN);
        t_over_a2.push_back(a != 0 ? T[r] / (a * a) : NAN);
        continue;
      }
      a_star.push_back(a / observables::nu0(density, T[r]));
      eta_star.push_back(a != 0 ? -pxy[r] / (observables::eta0(T[r]) * a) : NAN);
      n1.push_back((pxx[r] - pyy[r]) / (density * T[r]));
      n2.push_back((pyy[r] - pzz[r]) / (density * T[r]));
      t_over_a2.push_back(a != 0 ? T[r] / (a * a) : NAN);
    }
    if (mix) {
      // The reference scales nu0, eta0 are those of identical unit spheres: no reduced shear
      // rate or viscosity for a mixture (docs/output-formats.md).
      js["a_star"] = nullptr;
      js["eta_star"] = nullptr;
    } else {
      js["a_star"] = stat(a_star);
      js["eta_star"] = stat(eta_star);
    }
    js["N1"] = stat(n1);
    js["N2"] = stat(n2);
    js["T_over_a2"] = stat(t_over_a2);
    // Largest mode amplitudes over the whole stage (structure can come and go).
    json modes;
    for (const char* f : {"n", "T", "ux", "uy", "uz"}) {
      const std::string stem = std::string("mode_") + f;
      const std::vector<double> amp = col((stem + "_amp").c_str()),
                                floor = col((stem + "_floor").c_str());
      double best = 0, best_rel = 0, best_thermal = 0;
      for (std::size_t r : rows) {
        best = std::max(best, amp[r]);
        if (floor[r] > 0) best_rel = std::max(best_rel, amp[r] / floor[r]);
        if (T[r] > 0) best_thermal = std::max(best_thermal, amp[r] / std::sqrt(T[r]));
      }
      json m;
      m["max_amplitude"] = best;
      m["max_over_floor"] = best_rel;
      if (f[0] == 'u') m["max_thermal_units"] = best_thermal;
      modes[f] = m;
    }
    js["max_mode_amplitudes_k1"] = modes;
    // Steadiness of the window (the reproduction's criteria), and whether its means are rheology.
    {
      const std::vector<double> ux = col("mode_ux_amp"), nm = col("mode_n_amp"),
                                tm = col("mode_T_amp");
      std::vector<double> wT, wux, wn, wt;
      for (std::size_t r : window) {
        wT.push_back(T[r]);
        wux.push_back(ux[r] / std::sqrt(T[r]));
        wn.push_back(nm[r]);
        wt.push_back(tm[r] / T[r]);
      }
      const Steadiness st = judge_steadiness(n_particles, wT, wux, wn, wt, cfg.system.dimension);
      js["steady"] = st.steady;
      js["reasons"] = st.reasons;
      js["rheology_valid"] = st.steady && a != 0;
      if (a == 0) {
        js["rheology_note"] = "no shear in this stage (a = 0): no rheology";
      } else if (!st.steady) {
        js["rheology_note"] =
            "not a steady uniform shear (see reasons): the means are not steady-state rheology";
      }
    }
    js["order_parameter"] = order;
    js["complete"] = true;
    stages.push_back(js);
  }
  out["stages"] = stages;
  io::write_json_atomic(dir / "summary.json", out);
}

}  // namespace granshear::simulation
