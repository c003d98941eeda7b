// granshear run CONFIG.toml [--out DIR] [--set key=value ...] [--resume DIR] [--quiet]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "io/config.hpp"
#include "io/error.hpp"
#include "simulation/simulation.hpp"

namespace granshear::apps {

namespace {

struct RunArgs {
  std::string config;
  std::string out;
  std::vector<std::string> sets;
  std::string resume;
  bool quiet = false;
  std::uint64_t stop_at = 0;
};

std::string join_command_line(const RunArgs& a) {
  std::string s = "granshear run";
  if (!a.config.empty()) s += " " + a.config;
  if (!a.out.empty()) s += " --out " + a.out;
  for (const auto& x : a.sets) s += " --set " + x;
  return s;
}

// Set-up (configuration, initial state, output directory, checkpoint): a problem here is bad
// input, exit 2, and nothing has been written (or, for --resume, nothing changed).
std::optional<simulation::Simulation> set_up(const RunArgs& a, int& rc) {
  rc = 0;
  try {
    simulation::RunOptions opt;
    opt.quiet = a.quiet;
    if (a.stop_at > 0) opt.stop_at_collisions = a.stop_at;
    if (!a.resume.empty()) {
      if (!a.sets.empty()) {
        std::fprintf(stderr,
                     "granshear run: --set cannot be combined with --resume (a resumed "
                     "run continues with the configuration it was started with)\n");
        rc = 2;
        return std::nullopt;
      }
      opt.out_dir = a.resume;
      std::optional<io::RunConfig> expected;
      if (!a.config.empty()) expected = io::load_config(a.config);
      return simulation::Simulation::resume(opt, expected);
    }
    if (a.config.empty()) {
      std::fprintf(stderr, "granshear run: a CONFIG.toml is required (or --resume DIR)\n");
      rc = 2;
      return std::nullopt;
    }
    io::RunConfig cfg = io::load_config(a.config, a.sets);
    opt.out_dir =
        a.out.empty() ? std::filesystem::path(a.config).stem() : std::filesystem::path(a.out);
    opt.command_line = join_command_line(a);
    return simulation::Simulation::create(std::move(cfg), opt);
  } catch (const io::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    rc = 2;
  } catch (const simulation::SetupError& e) {
    std::fprintf(stderr, "granshear run: %s\n", e.what());
    rc = 2;
  } catch (const io::Error& e) {
    std::fprintf(stderr, "granshear run: %s\n", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granshear run: error: %s\n", e.what());
    rc = 1;
  }
  return std::nullopt;
}

int run_command(const RunArgs& a) {
  int rc = 0;
  std::optional<simulation::Simulation> sim = set_up(a, rc);
  if (!sim) return rc;
  // The run itself: whatever goes wrong now (inelastic collapse, a full disk, ...) is a
  // failure, exit 1, after the driver saved what it could (checkpoint, outputs, status.json).
  try {
    return sim->run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granshear run: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

void register_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a simulation described by a TOML configuration");
  cmd->add_option("config", args->config, "Configuration file (TOML); see docs/configuration.md");
  cmd->add_option("--out", args->out, "Output directory (default: the configuration's name)");
  cmd->add_option("--set", args->sets, "Override a key: --set stage.production.alpha=0.6")
      ->take_all()
      ->allow_extra_args(false);
  cmd->add_option("--resume", args->resume, "Continue the run in DIR from its checkpoint");
  cmd->add_flag("--quiet", args->quiet, "No progress or stage lines");
  cmd->add_option("--stop-at-collisions", args->stop_at,
                  "Testing: stop as if signalled once this many collisions are done")
      ->group("");
  cmd->callback([args]() {
    const int rc = run_command(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace granshear::apps
