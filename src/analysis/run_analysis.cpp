#include "analysis/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/csv.hpp"
#include "io/json.hpp"
#include "observables/blocking.hpp"
#include "simulation/summary.hpp"
#include "theory/stability.hpp"

namespace granshear::analysis {

namespace {

using json = nlohmann::ordered_json;

json number(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

template <class T>
json optional_number(const std::optional<T>& x) {
  return x ? number(static_cast<double>(*x)) : json(nullptr);
}

}  // namespace

RunAnalysis analyse_run(const std::filesystem::path& dir, const std::string& name) {
  RunAnalysis a;
  a.dir = dir;
  a.name = name.empty() ? dir.filename().string() : name;
  const json summary = io::read_json(dir / "summary.json");
  a.N = summary.at("N").get<std::size_t>();
  a.density = summary.at("density").get<double>();
  a.box = summary.at("box").get<double>();
  a.dimension = summary.value("dimension", 3);  // 2: hard disks, the modes along y
  const io::CsvTable table = io::read_csv(dir / "timeseries.csv");
  const std::vector<double> stage = table.column_as_double("stage");
  if (stage.empty()) throw std::runtime_error("run " + dir.string() + ": no samples");
  const double last_stage = *std::max_element(stage.begin(), stage.end());
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < stage.size(); ++r) {
    if (stage[r] == last_stage) rows.push_back(r);
  }
  auto column = [&](const char* c) {
    const std::vector<double> all = table.column_as_double(c);
    std::vector<double> v;
    v.reserve(rows.size());
    for (std::size_t r : rows) v.push_back(all[r]);
    return v;
  };
  const std::vector<double> coll = column("collisions"), time = column("time"), T = column("T");
  a.samples = rows.size();
  a.alpha = column("alpha").back();
  a.shear_rate = column("shear_rate").back();
  a.initial_temperature = T.front();
  a.production_collisions = coll.back() - coll.front();
  a.production_time = time.back() - time.front();

  // Steady-state window: the same transient cut as summary.json.
  const std::size_t skip = static_cast<std::size_t>(simulation::kSummarySkipFraction * rows.size());
  auto window = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(skip), v.end());
  };
  const observables::BlockingResult bt = observables::block_average(window(T));
  a.T_mean = bt.mean;
  a.T_relative_std = bt.relative_stddev;

  // Mode series in the units of the verdict rule.
  const std::vector<double> ux = column("mode_ux_amp"), n = column("mode_n_amp"),
                            tm = column("mode_T_amp");
  std::vector<double> ux_th(rows.size()), t_rel(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ux_th[k] = ux[k] / std::sqrt(T[k]);
    t_rel[k] = tm[k] / T[k];
  }
  a.max_mode_ux = *std::max_element(ux_th.begin(), ux_th.end());
  const std::vector<double> w_T = window(T), w_ux = window(ux_th), w_n = window(n),
                            w_t = window(t_rel);
  a.verdict = observables::stability_verdict({a.N, w_T, w_ux, w_n, w_t, a.dimension});

  // The mode that leaves its noise floor first, and its growth rate.
  std::optional<std::size_t> first;
  for (const char* f : {"ux", "n", "T", "uz"}) {
    const std::string stem = std::string("mode_") + f;
    const std::vector<double> amp = column((stem + "_amp").c_str()),
                              floor = column((stem + "_floor").c_str());
    const auto dep = observables::first_departure(amp, floor);
    if (dep && (!first || *dep < *first)) {
      first = dep;
      a.growing_mode = f;
      a.departure_collisions = coll[*dep];
      a.departure_time = time[*dep];
      a.growth = observables::fit_growth_rate(time, amp, floor);
    }
  }

  // Theory for the same density, alpha and box (stability_summary is at T = 1); in d = 2 for k
  // along y.
  const theory::StabilitySummary th =
      theory::stability_summary(a.density, a.alpha, static_cast<double>(a.N), 1.0, a.dimension);
  a.k_c = th.k_c;
  a.N_c = th.N_c;
  a.alpha_c = th.alpha_c;
  a.theory_shear_rate_T1 = th.shear_rate;
  a.predicted_growth_rate_T1 = th.growth_rate;
  a.predicted_growth_rate = th.growth_rate * std::sqrt(a.T_mean);
  return a;
}

json to_json(const RunAnalysis& a) {
  json j;
  j["name"] = a.name;
  j["dir"] = a.dir.string();
  j["N"] = a.N;
  j["dimension"] = a.dimension;
  j["alpha"] = a.alpha;
  j["density"] = a.density;
  j["box"] = a.box;
  j["shear_rate"] = a.shear_rate;
  j["samples"] = a.samples;
  j["production_collisions"] = a.production_collisions;
  j["production_time"] = a.production_time;
  j["initial_thermal_velocity"] = number(std::sqrt(a.initial_temperature));
  j["T_mean"] = number(a.T_mean);
  j["T_relative_std"] = number(a.T_relative_std);
  j["T_over_a2"] =
      a.shear_rate != 0 ? number(a.T_mean / (a.shear_rate * a.shear_rate)) : json(nullptr);
  j["max_mode_ux"] = number(a.max_mode_ux);
  j["growing_mode"] = a.growing_mode ? json(*a.growing_mode) : json(nullptr);
  j["departure_collisions"] = optional_number(a.departure_collisions);
  j["departure_time"] = optional_number(a.departure_time);
  j["measured_growth_rate"] = a.growth.ok ? number(a.growth.rate) : json(nullptr);
  j["measured_growth_rate_error"] = a.growth.ok ? number(a.growth.rate_error) : json(nullptr);
  j["growth_fit"] = a.growth.ok ? json("ok") : json(a.growth.reason);
  j["predicted_growth_rate"] = number(a.predicted_growth_rate);
  j["predicted_growth_rate_T1"] = number(a.predicted_growth_rate_T1);
  j["k_c"] = number(a.k_c);
  j["N_c"] = number(a.N_c);
  j["alpha_c"] = number(a.alpha_c);
  j["theory_shear_rate_T1"] = number(a.theory_shear_rate_T1);
  j["verdict"] = a.verdict.verdict();
  j["verdict_detail"] = a.verdict.reason;
  return j;
}

}  // namespace granshear::analysis
