#pragma once
// A run of granshear: the stages of a configuration, one engine per stage, sampled observables,
// snapshots, trajectory frames, checkpoints and the summary, in one output directory.
//
// Outputs (docs/output-formats.md): config.toml, timeseries.csv, profiles.csv, summary.json,
// trajectory.h5 (H5MD), snapshots/*.xyz, checkpoint.bin and checkpoint.prev.bin, status.json;
// DIR/run.lock is held for the whole run (run_lock.hpp).
//
// Determinism: the engine is a pure function of its state, sampling never changes the trajectory,
// and every schedule (samples, snapshots, frames, checkpoints) is a fixed function of the
// collision count or time. A run interrupted at any point and resumed from its checkpoint
// therefore writes exactly what an uninterrupted run writes.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "io/config.hpp"

namespace granshear::simulation {

// A problem found before the run starts that is not a configuration key (output directory
// unusable, existing run in the way, resume mismatch): reported like a ConfigError (exit 2).
class SetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::filesystem::path out_dir;
  bool quiet = false;
  std::string command_line;  // recorded in status.json
  // status.json is rewritten at least this often while a stage runs (and at every checkpoint).
  double status_every_seconds = 5;
  // For tests of interruption: act as if SIGTERM arrived once this many collisions are done.
  std::optional<std::uint64_t> stop_at_collisions;
};

class Simulation {
 public:
  // A new run: everything is validated (configuration, initial state, box versus cell grid,
  // output directory) before anything is written. Throws io::ConfigError or SetupError.
  static Simulation create(io::RunConfig config, const RunOptions& options);
  // Continue the run in options.out_dir from its checkpoint. If `expected` is given it must equal
  // the configuration the run was started with.
  static Simulation resume(const RunOptions& options,
                           const std::optional<io::RunConfig>& expected = std::nullopt);

  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;
  ~Simulation();

  // Run to the end (returns 0) or until SIGINT/SIGTERM (returns 128 + signal) after writing the
  // checkpoint and flushing every output. On an exception the outputs are flushed, status.json
  // says "failed" and the exception propagates; a checkpoint is written first only when the
  // state is known to be consistent (inelastic collapse, a CollapseError), otherwise the last
  // periodic one stays (simulation.cpp, run()).
  int run();

  const io::RunConfig& config() const;

 private:
  struct Impl;
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace granshear::simulation
