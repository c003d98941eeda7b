#include "sweep_aggregate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "granshear/version.hpp"
#include "io/config.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "io/number_format.hpp"
#include "observables/verdict.hpp"
#include "python_runner.hpp"
#include "sweep_directory.hpp"
#include "sweep_values.hpp"
#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/stability.hpp"
#include "theory/uniform_shear.hpp"

namespace granshear::apps::sweep {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

struct Stat {
  double mean = NAN, error = NAN;
};

Stat stat_of(const json& stage, const char* key) {
  Stat s;
  if (!stage.contains(key) || !stage[key].is_object()) return s;
  const json& j = stage[key];
  if (j.contains("mean") && j["mean"].is_number()) s.mean = j["mean"].get<double>();
  if (j.contains("error") && j["error"].is_number()) s.error = j["error"].get<double>();
  return s;
}

double json_number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

struct Theory {
  double N_c = NAN, alpha_c = NAN, T_over_a2 = NAN, eta_star = NAN, a_star = NAN,
         growth_rate_T1 = NAN;
};

// Navier-Stokes (Enskog) rheology of the energy-balance state at T = 1 in d dimensions:
// T/a^2 = 1 / a^2, a* = a / nu0 with nu0 = n T / eta0(T) ((16/5) n sqrt(pi T) for spheres,
// observables/pressure.hpp; 2 n sqrt(pi T) for disks), eta* = eta / eta0.
void rheology_theory(double density, double alpha, int dimension, Theory& t) {
  try {
    const double a = theory::energy_balance_shear_rate(density, 1.0, alpha, dimension);
    if (a > 0) {
      t.T_over_a2 = 1.0 / (a * a);
      t.a_star = dimension == 2 ? a * theory::eta0(1.0, 2) / density
                                : a / ((16.0 / 5.0) * density * std::sqrt(std::numbers::pi));
    }
    t.eta_star = theory::reduced_coefficients(density, alpha, dimension).eta_star;
  } catch (const std::exception&) {
  }
}

// The above plus the linear stability of a cube (d = 3, k along z) or square (d = 2, k along y)
// of N particles.
Theory theory_at(double density, double alpha, double N, int dimension) {
  Theory t;
  rheology_theory(density, alpha, dimension, t);
  try {
    const theory::StabilitySummary s = theory::stability_summary(density, alpha, N, 1.0, dimension);
    t.N_c = s.N_c;
    t.alpha_c = s.alpha_c;
    t.growth_rate_T1 = s.growth_rate;
  } catch (const std::exception&) {
  }
  return t;
}

// Largest real part of the longitudinal (n, T, u_z) block at k: the heat-mode branch that goes
// unstable, at the run's own state (measured temperature, imposed shear rate; the base state is
// then not exactly steady, docs/theory.md). In d = 2 (k along y) n, T, u_x and u_y are coupled by
// the shear and have no separate longitudinal block: the largest real part of the whole spectrum.
double heat_mode_rate(double density, double T, double alpha, double shear_rate, double k,
                      int dimension) {
  try {
    const theory::LinearizedHydrodynamics op(density, T, alpha, shear_rate, dimension);
    if (dimension == 2) return theory::growth_rate(op, k);
    const Eigen::EigenSolver<Eigen::Matrix3d> es(op.longitudinal_block(k), false);
    double best = -INFINITY;
    for (int i = 0; i < 3; ++i) best = std::max(best, es.eigenvalues()[i].real());
    return best;
  } catch (const std::exception&) {
    return NAN;
  }
}

json finite(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

// CPU seconds of a run directory (the sum of RUNDIR/cpu_seconds, one line per attempt, written by
// workflow/scripts/run_one.sh) and its collisions (status.json); null where absent.
void cost_of(const fs::path& run_dir, json& out) {
  out["cpu_seconds"] = nullptr;
  out["collisions"] = nullptr;
  std::ifstream f(run_dir / "cpu_seconds");
  double cpu = 0;
  bool any = false;
  for (std::string line; std::getline(f, line);) {
    if (auto v = io::parse_double(line)) {
      cpu += *v;
      any = true;
    }
  }
  if (any) out["cpu_seconds"] = cpu;
  try {
    const json s = io::read_json(run_dir / "status.json");
    if (s.contains("collisions") && s["collisions"].is_number())
      out["collisions"] = s["collisions"];
  } catch (const std::exception&) {
  }
}

// The temperature samples of the last stage of a run ("T" of timeseries.csv), for the state of
// a growth fit's window.
std::vector<double> production_temperatures(const fs::path& run_dir) {
  std::vector<double> T;
  const io::CsvTable t = io::read_csv(run_dir / "timeseries.csv");
  const std::size_t ci = t.column_index("T");
  const std::size_t si = t.column_index("stage");
  if (t.rows.empty()) return T;
  const std::string last = t.rows.back()[si];
  for (const auto& row : t.rows) {
    if (row[si] == last) T.push_back(io::parse_double(row[ci]).value_or(NAN));
  }
  return T;
}

}  // namespace

int aggregate_command(const fs::path& dir_arg, const std::string& report_dir) {
  const fs::path dir = normal_directory(dir_arg);
  if (!fs::is_regular_file(dir / "runs.csv")) {
    std::fprintf(stderr,
                 "granshear sweep --aggregate: %s has no runs.csv (not a sweep directory?)\n",
                 dir.c_str());
    return kUsageExit;
  }
  io::CsvTable table;
  try {
    table = io::read_csv(dir / "runs.csv");
    for (const char* c : {"id", "N", "density", "alpha", "replica", "seed", "dir"})
      table.column_index(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granshear sweep --aggregate: %s/runs.csv: %s\n", dir.c_str(), e.what());
    return kUsageExit;
  }
  // The dimension of the sweep's runs (sweep.json; 3 for sweeps planned before it was recorded).
  int dimension = 3;
  try {
    dimension = io::read_json(dir / "sweep.json").value("dimension", 3);
  } catch (const std::exception&) {
  }
  json runs = json::array();
  std::vector<std::string> unfinished;
  std::set<double> densities, alphas;
  for (const auto& row : table.rows) {
    json r;
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const std::string& col = table.columns[c];
      if (col == "id" || col == "dir" || col == "melt" || col == "config" || col == "time" ||
          col == "partition" || col == "account") {
        r[col] = row[c];
      } else if (auto v = io::parse_double(row[c])) {
        r[col] = *v;
      } else {
        r[col] = nullptr;
      }
    }
    const std::string id = r["id"];
    const double N = r["N"].get<double>(), density = r["density"].get<double>(),
                 alpha = r["alpha"].get<double>();
    densities.insert(density);
    alphas.insert(alpha);
    const fs::path run_dir = dir / r["dir"].get<std::string>();
    const std::string state = run_state(run_dir);
    r["state"] = state;
    cost_of(run_dir, r);
    const Theory th = theory_at(density, alpha, N, dimension);
    r["theory"] = {{"N_c", finite(th.N_c)},
                   {"alpha_c", finite(th.alpha_c)},
                   {"T_over_a2", finite(th.T_over_a2)},
                   {"eta_star", finite(th.eta_star)},
                   {"a_star", finite(th.a_star)},
                   {"growth_rate_T1", finite(th.growth_rate_T1)}};
    if (state != "finished") {
      unfinished.push_back(id + " (" + state + ")");
      runs.push_back(r);
      continue;
    }
    try {
      const analysis::RunAnalysis ra = analysis::analyse_run(run_dir, id);
      const json summary = io::read_json(run_dir / "summary.json");
      json stage;
      for (const auto& s : summary.at("stages")) {
        if (s.value("complete", false)) stage = s;  // the last stage with samples: the analysed one
      }
      json a = analysis::to_json(ra);
      for (const char* q : {"T_over_a2", "a_star", "eta_star", "N1", "N2"}) {
        const Stat s = stat_of(stage, q);
        a[std::string(q) + "_stat"] = {{"mean", finite(s.mean)}, {"error", finite(s.error)}};
      }
      const json modes = stage.contains("max_mode_amplitudes_k1") ? stage["max_mode_amplitudes_k1"]
                                                                  : json::object();
      auto mode = [&](const char* f, const char* k) {
        return modes.contains(f) ? json_number(modes[f], k) : NAN;
      };
      a["max_uy_thermal"] = finite(mode("uy", "max_thermal_units"));
      a["max_uz_thermal"] = finite(mode("uz", "max_thermal_units"));
      a["max_n_over_floor"] = finite(mode("n", "max_over_floor"));
      a["max_T_over_floor"] = finite(mode("T", "max_over_floor"));
      const observables::StabilityVerdict& v = ra.verdict;
      a["evidence"] = {{"T_samples", v.T_samples},
                       {"T_mean", finite(v.T_mean)},
                       {"T_relative_std", finite(v.T_relative_std)},
                       {"T_relative_std_bound", finite(v.T_relative_std_bound)},
                       {"unsteady_T", v.unsteady_T},
                       {"ux_floor", finite(v.ux_floor)},
                       {"ux_threshold", finite(v.ux_threshold)},
                       {"ux_fraction_above", finite(v.ux_fraction_above)},
                       {"ux_max", finite(v.ux_max)},
                       {"flow_structure", v.flow_structure},
                       {"density_floor", finite(v.density_floor)},
                       {"density_threshold", finite(v.density_threshold)},
                       {"density_fraction_above", finite(v.density_fraction_above)},
                       {"density_max", finite(v.density_max)},
                       {"density_structure", v.density_structure},
                       {"temperature_floor", finite(v.temperature_floor)},
                       {"temperature_threshold", finite(v.temperature_threshold)},
                       {"temperature_fraction_above", finite(v.temperature_fraction_above)},
                       {"temperature_max", finite(v.temperature_max)},
                       {"temperature_structure", v.temperature_structure},
                       {"sustained_fraction", finite(v.sustained_fraction)}};
      // The theory's heat-mode eigenvalue at the run's own state: the mean measured T over the
      // growth fit's window (else the production's first sample), the imposed shear rate.
      double T_fit = ra.initial_temperature;
      if (ra.growth.ok) {
        const std::vector<double> T = production_temperatures(run_dir);
        double s = 0;
        std::size_t n = 0;
        for (std::size_t i = ra.growth.first; i < ra.growth.last && i < T.size(); ++i) {
          if (std::isfinite(T[i])) {
            s += T[i];
            ++n;
          }
        }
        if (n > 0) T_fit = s / static_cast<double>(n);
        a["growth_fit_window"] = {{"first_sample", ra.growth.first},
                                  {"last_sample", ra.growth.last},
                                  {"points", ra.growth.n_points}};
      }
      a["T_growth_window"] = finite(T_fit);
      a["heat_mode_rate_own_state"] = finite(heat_mode_rate(
          density, T_fit, alpha, ra.shear_rate, 2.0 * std::numbers::pi / ra.box, dimension));
      r["analysis"] = a;
    } catch (const std::exception& e) {
      r["state"] = "error";
      r["error"] = e.what();
      std::fprintf(stderr, "[aggregate] cannot analyse %s: %s\n", id.c_str(), e.what());
    }
    runs.push_back(r);
  }
  json melts = json::array();
  if (fs::is_regular_file(dir / "melts.csv")) {
    const io::CsvTable mt = io::read_csv(dir / "melts.csv");
    for (const auto& row : mt.rows) {
      json m;
      m["id"] = row[mt.column_index("id")];
      m["N"] = io::parse_double(row[mt.column_index("N")]).value_or(NAN);
      m["density"] = io::parse_double(row[mt.column_index("density")]).value_or(NAN);
      m["replica"] = io::parse_double(row[mt.column_index("replica")]).value_or(NAN);
      const fs::path md = dir / row[mt.column_index("dir")];
      m["state"] = run_state(md);
      cost_of(md, m);
      melts.push_back(m);
    }
  }

  // The theory's curves: N_c(alpha) and the rheology per density; N_c(density) per alpha.
  json curves = json::array();
  double alpha_lo = alphas.empty() ? 0.5 : std::clamp(*alphas.begin() - 0.1, 0.05, 0.9);
  for (double density : densities) {
    std::vector<theory::AlphaCurvePoint> curve;
    try {
      curve = theory::critical_curve_vs_alpha(density, 241, alpha_lo, dimension);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[aggregate] no theory curve at density %g: %s\n", density, e.what());
    }
    for (const auto& p : curve) {
      Theory t;
      rheology_theory(density, p.alpha, dimension, t);
      curves.push_back({{"density", density},
                        {"alpha", p.alpha},
                        {"k_c", finite(p.k_c)},
                        {"N_c", finite(p.N_c)},
                        {"T_over_a2", finite(t.T_over_a2)},
                        {"eta_star", finite(t.eta_star)},
                        {"a_star", finite(t.a_star)}});
    }
  }
  json density_lines = json::array();
  for (double alpha : alphas) {
    // n sigma^3 up to 0.5 (spheres), n sigma^2 up to 0.9 (disks, area fraction 0.71).
    const double n_max = dimension == 2 ? 0.9 : 0.5;
    for (int i = 0; i <= 120; ++i) {
      const double n = 0.01 + (n_max - 0.01) * i / 120.0;
      double N_c = NAN, k_c = NAN;
      try {
        const theory::StabilitySummary s =
            theory::stability_summary(n, alpha, 1000.0, 1.0, dimension);
        N_c = s.N_c;
        k_c = s.k_c;
      } catch (const std::exception&) {
      }
      density_lines.push_back(
          {{"alpha", alpha}, {"density", n}, {"k_c", finite(k_c)}, {"N_c", finite(N_c)}});
    }
  }

  // Per (density, alpha) line of N: the theory's growth rate at k1 = 2 pi / L against the box
  // size, 97 sizes evenly spaced in log N from a third of the smallest N to three times the
  // largest (the size-scan figure of docs/two-dimensions.md).
  std::map<std::pair<double, double>, std::pair<double, double>> n_range;
  for (const json& r : runs) {
    const auto key = std::make_pair(r["density"].get<double>(), r["alpha"].get<double>());
    const double N = r["N"].get<double>();
    auto [it, fresh] = n_range.try_emplace(key, N, N);
    it->second.first = std::min(it->second.first, N);
    it->second.second = std::max(it->second.second, N);
  }
  json size_lines = json::array();
  for (const auto& [key, range] : n_range) {
    const double lo = std::log(range.first / 3.0), hi = std::log(range.second * 3.0);
    for (int i = 0; i <= 96; ++i) {
      const double N = std::exp(lo + (hi - lo) * i / 96.0);
      json p = {{"density", key.first}, {"alpha", key.second}, {"N", N}};
      try {
        const theory::StabilitySummary s =
            theory::stability_summary(key.first, key.second, N, 1.0, dimension);
        p["box_length"] = finite(s.box_length);
        p["growth_rate_T1"] = finite(s.growth_rate);
        p["N_c"] = finite(s.N_c);
      } catch (const std::exception&) {
        p["box_length"] = nullptr;
        p["growth_rate_T1"] = nullptr;
        p["N_c"] = nullptr;
      }
      size_lines.push_back(p);
    }
  }

  json out;
  out["version"] = std::string(kVersion) + " (" + kGitDescribe + ")";
  out["sweep_dir"] = dir.string();
  out["runs_total"] = runs.size();
  out["finished"] = runs.size() - unfinished.size();
  out["unfinished"] = unfinished;
  out["dimension"] = dimension;
  out["verdict_rule"] = std::string(observables::stability_rule_text());
  if (dimension == 2) {
    out["verdict_rule"] =
        out["verdict_rule"].get<std::string>() +
        " Hard disks (d = 2): the modes are along y (k = 2 pi / L along the gradient), the "
        "temperature mode's floor is 2 / sqrt(N) and T's noise sqrt(2 / (2 N)) (d = 2 degrees "
        "of freedom).";
  }
  out["theory_note"] =
      dimension == 2
          ? "Enskog / Navier-Stokes for hard disks (d = 2, docs/theory.md): k along y, N_c = n (2 "
            "pi / k_c)^2 of a square box; T/a^2 = 1 / a(T=1)^2 at the d = 2 energy-balance shear "
            "rate; eta* = eta / eta0 (eta0 = sqrt(T / pi) / 2); a* = a / nu0 (nu0 = n T / eta0); "
            "growth_rate_T1 = the largest Re lambda at k = 2 pi / L along y at T = 1"
          : "Enskog / Navier-Stokes (docs/theory.md): N_c = n (2 pi / k_c)^3; T/a^2 = 1 / "
            "a(T=1)^2 at the energy-balance shear rate; eta* = eta / eta0; a* = a / nu0; "
            "growth_rate_T1 = the largest Re lambda at k = 2 pi / L at T = 1";
  try {
    out["plan"] = io::read_json(dir / "sweep.json");
  } catch (const std::exception&) {
    out["plan"] = nullptr;
  }
  out["runs"] = runs;
  out["melts"] = melts;
  out["theory_curves"] = curves;
  out["theory_density_lines"] = density_lines;
  out["theory_size_lines"] = size_lines;
  io::write_json_atomic(dir / "analysis.json", out);

  if (!unfinished.empty()) {
    std::fprintf(stderr,
                 "[aggregate] %zu of %zu runs are not finished and are left out of the verdicts "
                 "and the plots: %s\n",
                 unfinished.size(), runs.size(), io::join_keys(unfinished).c_str());
  }
  std::vector<std::string> args = {dir.string()};
  if (!report_dir.empty()) args.insert(args.end(), {"--report", fs::absolute(report_dir).string()});
  const int py = run_python_module("granshear.sweep_aggregate", args);
  if (py != 0) {
    std::fprintf(stderr, "[aggregate] the Python aggregate failed (exit %d)\n", py);
    return 1;
  }
  return 0;
}
}  // namespace granshear::apps::sweep
