#include "simulation/summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granshear/version.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "observables/blocking.hpp"
#include "observables/pressure.hpp"

namespace granshear::simulation {

namespace {

using json = nlohmann::ordered_json;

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
  return j;
}

}  // namespace

void write_summary_json(const std::filesystem::path& dir, const io::RunConfig& cfg,
                        std::size_t n_particles, double box) {
  const io::CsvTable table = io::read_csv(dir / "timeseries.csv");
  const double density = static_cast<double>(n_particles) / (box * box * box);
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
  out["density"] = density;
  out["box"] = box;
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
    js["name"] = cfg.stages[s].name;
    js["alpha"] = cfg.stages[s].alpha;
    js["tc"] = cfg.stages[s].tc;
    js["samples"] = rows.size();
    if (rows.empty()) {
      js["complete"] = false;
      stages.push_back(js);
      continue;
    }
    const std::vector<double> shear = col("shear_rate");
    js["shear_rate"] = shear[rows.back()];
    js["shear_rate_from"] = cfg.stages[s].shear_rate.energy_balance ? "energy-balance" : "config";
    js["first_collisions"] = collisions[rows.front()];
    js["last_collisions"] = collisions[rows.back()];
    js["first_time"] = time[rows.front()];
    js["last_time"] = time[rows.back()];
    const std::size_t skip = static_cast<std::size_t>(kSummarySkipFraction * rows.size());
    const std::vector<std::size_t> window(rows.begin() + skip, rows.end());
    js["window_first_collisions"] = collisions[window.front()];
    auto series = [&](const std::vector<double>& c) {
      std::vector<double> v;
      for (std::size_t r : window) v.push_back(c[r]);
      return v;
    };
    for (const char* name : kSeries) js[name] = stat(series(col(name)));
    // Reduced quantities per sample, then averaged: a* = a / nu0(T), eta* = -P_xy / (eta0(T) a),
    // and the normal stress differences in units of n T.
    const double a = shear[rows.back()];
    const std::vector<double> pxy = col("Pxy"), pxx = col("Pxx"), pyy = col("Pyy"),
                              pzz = col("Pzz");
    std::vector<double> a_star, eta_star, n1, n2, t_over_a2;
    for (std::size_t r : window) {
      a_star.push_back(a / observables::nu0(density, T[r]));
      eta_star.push_back(a != 0 ? -pxy[r] / (observables::eta0(T[r]) * a) : NAN);
      n1.push_back((pxx[r] - pyy[r]) / (density * T[r]));
      n2.push_back((pyy[r] - pzz[r]) / (density * T[r]));
      t_over_a2.push_back(a != 0 ? T[r] / (a * a) : NAN);
    }
    js["a_star"] = stat(a_star);
    js["eta_star"] = stat(eta_star);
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
    js["complete"] = true;
    stages.push_back(js);
  }
  out["stages"] = stages;
  io::write_json_atomic(dir / "summary.json", out);
}

}  // namespace granshear::simulation
