// granshear run CONFIG.toml [--out DIR] [--set key=value ...] [--resume DIR] [--quiet]
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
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
  double status_every = 5;
};

std::string join_command_line(const RunArgs& a) {
  std::string s = "granshear run";
  if (!a.config.empty()) s += " " + a.config;
  if (!a.out.empty()) s += " --out " + a.out;
  if (!a.resume.empty()) s += " --resume " + a.resume;
  for (const auto& x : a.sets) s += " --set " + x;
  return s;
}

// A configuration file with nothing but blank lines and comments: say so (the parser would
// only miss its [[stage]]).
void refuse_empty_config(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return;  // load_config names the problem
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    const auto k = line.find_first_not_of(" \t\r");
    if (k != std::string::npos && line[k] != '#') return;
  }
  if (f.bad()) return;
  throw io::ConfigError("", "config: " + path +
                                " is empty: a run configuration needs a [system] table and at "
                                "least one [[stage]] (docs/configuration.md; examples/ holds "
                                "complete ones)");
}

// The directory holding `config` if it is a run directory (its config.toml, say): running it
// there without --out would start a new run nested inside, in DIR/<name>/.
std::optional<std::filesystem::path> run_directory_of(const std::string& config) {
  namespace fs = std::filesystem;
  fs::path d = fs::path(config).parent_path();
  if (d.empty()) d = ".";
  for (const char* f : {"checkpoint.bin", "checkpoint.prev.bin", "status.json", "run.lock"}) {
    std::error_code ec;
    if (fs::exists(d / f, ec)) return d;
  }
  return std::nullopt;
}

// Set-up (configuration, initial state, output directory, checkpoint): a problem here is bad
// input, exit 2, and nothing has been written (or, for --resume, nothing changed).
std::optional<simulation::Simulation> set_up(const RunArgs& a, int& rc) {
  rc = 0;
  try {
    simulation::RunOptions opt;
    opt.quiet = a.quiet;
    if (a.stop_at > 0) opt.stop_at_collisions = a.stop_at;
    opt.status_every_seconds = a.status_every;
    if (!a.resume.empty()) {
      if (!a.sets.empty()) {
        fmt::print(stderr,
                   "granshear run: --set cannot be combined with --resume (a resumed "
                   "run continues with the configuration it was started with)\n");
        rc = 2;
        return std::nullopt;
      }
      opt.out_dir = a.resume;
      opt.command_line = join_command_line(a);
      std::optional<io::RunConfig> expected;
      if (!a.config.empty()) {
        refuse_empty_config(a.config);
        expected = io::load_config(a.config);
      }
      return simulation::Simulation::resume(opt, expected);
    }
    if (a.config.empty()) {
      fmt::print(stderr, "granshear run: a CONFIG.toml is required (or --resume DIR)\n");
      rc = 2;
      return std::nullopt;
    }
    refuse_empty_config(a.config);
    io::RunConfig cfg = io::load_config(a.config, a.sets);
    if (a.out.empty()) {
      if (const auto d = run_directory_of(a.config)) {
        const std::string name = std::filesystem::path(a.config).filename().string();
        fmt::print(stderr,
                   "granshear run: {} belongs to the run in '{}': without --out it would "
                   "start a new run nested inside it ('{}'). Run it again into a new "
                   "directory with --out (from that directory: granshear run {} --out "
                   "../NEWDIR), or continue that run with granshear run --resume {}\n",
                   a.config, d->string(), (*d / std::filesystem::path(a.config).stem()).string(),
                   name, d->string());
        rc = 2;
        return std::nullopt;
      }
    }
    opt.out_dir =
        a.out.empty() ? std::filesystem::path(a.config).stem() : std::filesystem::path(a.out);
    opt.command_line = join_command_line(a);
    return simulation::Simulation::create(std::move(cfg), opt);
  } catch (const io::ConfigError& e) {
    fmt::print(stderr, "{}\n", e.what());
    rc = 2;
  } catch (const simulation::SetupError& e) {
    fmt::print(stderr, "granshear run: {}\n", e.what());
    rc = 2;
  } catch (const io::Error& e) {
    fmt::print(stderr, "granshear run: {}\n", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "granshear run: error: {}\n", e.what());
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
    fmt::print(stderr, "granshear run: error: {}\n", e.what());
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
  cmd->add_option("--status-every", args->status_every,
                  "Testing: seconds between status.json updates within a stage (default 5)")
      ->check(CLI::PositiveNumber)
      ->group("");
  cmd->callback([args]() {
    const int rc = run_command(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace granshear::apps
