// granshear modes RUN_DIR [--m 1,2,3] [--out DIR] [--window-start T] [--window-end T]
//                         [--stage S] [--no-plots]
// The run's hydrodynamic mode dynamics against the linear theory, mode by mode (issue 9,
// docs/modes.md): modes.json, modes_report.md and PNG plots (python/granshear/modes_plots.py).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "analysis/mode_analysis.hpp"
#include "commands.hpp"
#include "io/json.hpp"
#include "python_runner.hpp"

namespace granshear::apps {
namespace {

namespace fs = std::filesystem;
constexpr int kUsageExit = 2;

struct ModesArgs {
  std::string run_dir;
  std::optional<std::string> m, out, window_start, window_end, stage;
  bool no_plots = false;
};

[[noreturn]] void usage_error(const std::string& message) {
  std::cerr << "granshear modes: " << message << '\n';
  throw CLI::RuntimeError(kUsageExit);
}

double parse_time(const std::string& option, const std::string& text) {
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(x)) {
    usage_error(option + " '" + text + "' is not a finite number (a simulation time)");
  }
  return x;
}

int parse_int(const std::string& option, const std::string& text, int lo) {
  int x = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || ptr != text.data() + text.size() || x < lo) {
    usage_error(option + " '" + text + "' is not an integer >= " + std::to_string(lo));
  }
  return x;
}

std::vector<int> parse_modes(const std::string& text) {
  std::vector<int> m;
  std::set<int> seen;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
    if (b == std::string::npos) usage_error("--m '" + text + "': empty entry");
    const int v = parse_int("--m entry", item.substr(b, e - b + 1), 1);
    if (!seen.insert(v).second)
      usage_error("--m '" + text + "': m = " + std::to_string(v) + " repeated");
    m.push_back(v);
  }
  if (m.empty()) usage_error("--m '" + text + "': give mode numbers, e.g. --m 1,2,3");
  return m;
}

int run_modes(const ModesArgs& a, const std::vector<std::string>& extras) {
  if (!extras.empty()) {
    std::string x;
    for (const auto& e : extras) x += " '" + e + "'";
    usage_error("unexpected argument(s):" + x +
                " (usage: granshear modes RUN_DIR [--m 1,2,3] [--out DIR] [--window-start T] "
                "[--window-end T] [--stage S] [--no-plots])");
  }
  if (a.run_dir.empty()) usage_error("RUN_DIR is required (a directory written by granshear run)");
  const fs::path dir = a.run_dir;
  if (!fs::is_directory(dir)) usage_error("RUN_DIR '" + a.run_dir + "' is not a directory");
  if (!fs::exists(dir / "timeseries.csv")) {
    usage_error("'" + a.run_dir + "' is not a run directory (no timeseries.csv)");
  }
  analysis::ModeAnalysisOptions opt;
  const std::pair<const char*, const std::optional<std::string>*> given[] = {
      {"--m", &a.m},
      {"--out", &a.out},
      {"--window-start", &a.window_start},
      {"--window-end", &a.window_end},
      {"--stage", &a.stage}};
  for (const auto& [name, o] : given) {
    if (*o && (*o)->empty()) usage_error(std::string(name) + " needs a value (see --help)");
  }
  if (a.m) opt.m = parse_modes(*a.m);
  if (a.window_start) opt.window_start = parse_time("--window-start", *a.window_start);
  if (a.window_end) opt.window_end = parse_time("--window-end", *a.window_end);
  if (opt.window_start && opt.window_end && !(*opt.window_start < *opt.window_end)) {
    usage_error("--window-start " + *a.window_start + " must be before --window-end " +
                *a.window_end);
  }
  const int stage = a.stage ? parse_int("--stage", *a.stage, 0) : -1;
  const fs::path out = a.out ? fs::path(*a.out) : dir / "modes";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    usage_error("cannot create output directory '" + out.string() + "': " + ec.message());
  }

  analysis::ModeSeries series;
  try {
    series = analysis::read_mode_series(dir, stage);
  } catch (const std::exception& e) {
    usage_error(std::string("cannot read the run: ") + e.what());
  }
  analysis::ModeAnalysis result;
  try {
    result = analysis::analyse_modes(series, opt);
  } catch (const std::invalid_argument& e) {
    usage_error(e.what());
  }
  result.dir = dir;
  if ((opt.window_start || opt.window_end) && !result.window.ok) {
    usage_error(fmt::format(
        "the window given holds {} samples of the stage (at least 16 needed; the stage spans "
        "t = {:g} to {:g})",
        result.window.last - result.window.first, series.time.front(), series.time.back()));
  }
  io::write_json_atomic(out / "modes.json", analysis::to_json(result));

  int rc = 0;
  if (a.no_plots) {
    fmt::print("plots: not made (--no-plots)\n");
  } else {
    // The plotting script prints on stdout each file written and, for a plot it does not make,
    // "not made: FILE: why".
    std::fflush(stdout);
    const int py = run_python_module("granshear.modes_plots", {out.string()});
    if (py != 0) {
      fmt::print(stderr, "granshear modes: plots failed (exit {}); modes.json is written\n", py);
      fmt::print(
          "plots: not made: the plotting script (python -m granshear.modes_plots) failed "
          "with exit status {}; its error is on stderr\n",
          py);
      rc = 1;
    }
  }
  // The report is made from modes.json, with the plots that exist (none with --no-plots).
  std::fflush(stdout);
  std::vector<std::string> report_args = {out.string()};
  if (a.no_plots) report_args.emplace_back("--no-plots");
  const int md = run_python_module("granshear.modes_report", report_args);
  if (md != 0) {
    fmt::print(stderr,
               "granshear modes: cannot write {} (python -m granshear.modes_report: exit {})\n",
               (out / "modes_report.md").string(), md);
    return 1;
  }
  // A short summary on stdout.
  fmt::print("window: t = {:.6g} to {:.6g} ({}), T = {:.5g}{}\n", result.window.t_start,
             result.window.t_end, result.window.stationary ? "stationary" : "NOT stationary",
             result.window.T_mean,
             result.resampled ? "; interpolated grid (sampled by collisions)" : "");
  for (const auto& m : result.modes) {
    for (const auto& b : m.branches) {
      if (!b.ok) continue;
      fmt::print(
          "m = {} {:<8} gamma = {:.4g} +- {:.2g} (theory {:.4g})  omega = {:.4g} +- {:.2g} "
          "(theory {:.4g})\n",
          m.m, b.branch, b.gamma, b.gamma_error, b.theory_gamma, b.omega, b.omega_error,
          b.theory_omega);
    }
  }
  if (result.first_departure) {
    const auto& g =
        result.modes[result.first_departure->first].growth[result.first_departure->second];
    fmt::print("first departure: {} (m = {}) at t = {:.5g}{}\n", g.field, g.m, g.departure_time,
               g.fit.ok ? ", rate " + std::to_string(g.fit.rate) : "");
  }
  fmt::print("{}\n", (out / "modes_report.md").string());
  return rc;
}

}  // namespace

void register_modes_command(CLI::App& app) {
  auto args = std::make_shared<ModesArgs>();
  CLI::App* cmd = app.add_subcommand(
      "modes", "Hydrodynamic modes of a run against the linear theory, mode by mode");
  cmd->add_option("RUN_DIR", args->run_dir, "Run directory (written by granshear run)");
  cmd->add_option("--m", args->m, "Mode numbers, comma separated (default: all stored)");
  cmd->add_option("--out", args->out, "Output directory (default: RUN_DIR/modes)");
  cmd->add_option("--window-start", args->window_start,
                  "Start of the stationary window (simulation time; default: chosen)");
  cmd->add_option("--window-end", args->window_end, "End of the window (default: end of stage)");
  cmd->add_option("--stage", args->stage, "Stage index (default: the last)");
  cmd->add_flag("--no-plots", args->no_plots, "Skip the PNG plots");
  // A value option given without its value reaches the callback as "" (a usage error, exit 2)
  // rather than a CLI11 parse error.
  for (const char* name : {"--m", "--out", "--window-start", "--window-end", "--stage"}) {
    cmd->get_option(name)->expected(0, 1);
  }
  cmd->allow_extras();
  cmd->callback([args, cmd]() {
    const int rc = run_modes(*args, cmd->remaining());
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace granshear::apps
