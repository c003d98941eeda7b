// granshear plot: the figures of one run directory (python/granshear/plot_run.py), so users look
// at their own runs the way the reproduction's figures are made. See docs/figures.md.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "python_runner.hpp"

namespace granshear::apps {
namespace {

namespace fs = std::filesystem;

constexpr int kUsageExit = 2;

struct PlotArgs {
  std::string run_dir;
  std::string out;
  int snapshots = 4;
};

int plot_command(const PlotArgs& a) {
  std::error_code ec;
  const fs::path dir(a.run_dir);
  if (!fs::is_directory(dir, ec)) {
    std::cerr << "granshear plot: " << a.run_dir << ": no such directory\n";
    return kUsageExit;
  }
  if (!fs::is_regular_file(dir / "timeseries.csv", ec)) {
    std::cerr << "granshear plot: " << a.run_dir
              << ": no timeseries.csv (not a granshear run directory?)\n";
    return kUsageExit;
  }
  if (a.snapshots < 1) {
    std::cerr << "granshear plot: --snapshots must be at least 1\n";
    return kUsageExit;
  }
  std::vector<std::string> args{a.run_dir, "--snapshots", std::to_string(a.snapshots)};
  if (!a.out.empty()) {
    args.emplace_back("--out");
    args.push_back(a.out);
  }
  return run_python_module("granshear.plot_run", args);
}

}  // namespace

void register_plot_command(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Figures of a run directory: temperature, Fourier modes, v_x(y), v_x - a y against z "
      "with the sine fit, density along z, stresses (PNG files; see docs/figures.md)");
  cmd->add_option("run_dir", args->run_dir, "Run directory (written by granshear run)")->required();
  cmd->add_option("--out", args->out, "Output directory (default: RUN_DIR/figures)");
  cmd->add_option("--snapshots", args->snapshots,
                  "Number of snapshots to plot, spread over the last stage (default 4)");
  cmd->callback([args]() {
    const int rc = plot_command(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace granshear::apps
