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
#include <vector>

#include "core/snapshot.hpp"
#include "engine/accumulators.hpp"
#include "io/config.hpp"
#include "observables/fourier_modes.hpp"
#include "observables/profiles.hpp"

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

  // --- Finer control, for the Python interface (python/src/core_module.cpp; docs/python.md) ---
  // The same driver and the same outputs as run(): the schedule of the configuration (stages,
  // samples, snapshots, frames, checkpoints) is a fixed function of the collision count or time,
  // so a run driven in pieces writes exactly what one call of run() writes.

  // Where run_until stopped.
  enum class Pause { kFinished, kLimit, kStageEnd, kInterrupted };
  struct Limits {
    std::uint64_t collisions = ~0ull;  // stop once this many collisions (in all) are done
    double time = 0;                   // stop at this absolute time (if has_time)
    bool has_time = false;
    bool stage_end = false;  // stop after the current stage ends (its end-of-stage outputs written)
  };
  // Run the schedule until a limit, the end of the schedule or SIGINT/SIGTERM (then the
  // checkpoint is written as by run(), and kInterrupted returned; interrupted_signal() says
  // which). Errors propagate as from run().
  Pause run_until(const Limits& limits);
  int interrupted_signal() const;

  struct Status {
    std::uint64_t collisions = 0, events = 0;
    double time = 0;
    int stage = 0;  // index of the current stage (== stages once finished)
    int stages = 0;
    std::string stage_name;
    double alpha = 1, tc = 0, shear_rate = 0;
    double box = 0;  // L (the Lees-Edwards offset is in snapshot())
    std::size_t particles = 0;
    bool finished = false;
  };
  Status status();
  // All grains at the current time (positions in the primary cell, lab velocities), a copy.
  Snapshot snapshot();

  // Everything a sample of timeseries.csv holds, measured now. The windowed quantities (pressure
  // tensor, Z, collision and dissipation rates) cover the time since the window's start: the
  // previous observe(true) or the last change of rule or stage (NaN for an empty window).
  // restart_window: the window starts again now.
  struct Observation {
    std::vector<std::string> names;
    std::vector<double> values;
    observables::Profile profile_y, profile_z;
    std::vector<observables::ModeSet> modes;
    Accumulators window;  // the engine's sums over the window (time = its duration)
  };
  Observation observe(bool restart_window = true);

  // Change the collision rule or the shear rate of the current stage from now on (unset: keep).
  // The engine is rebuilt from the current state as at a stage boundary (a run changed here
  // continues like a two-stage configuration changed at the same point); the next stage starts
  // with its configured values. The change is recorded in the checkpoint.
  void change(std::optional<double> alpha, std::optional<double> tc,
              std::optional<io::ShearRate> shear_rate);

  // Write checkpoint.bin now (outputs flushed and synced first) and summary.json.
  void write_checkpoint();
  const std::filesystem::path& out_dir() const;

 private:
  struct Impl;
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace granshear::simulation
