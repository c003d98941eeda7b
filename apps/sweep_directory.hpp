#pragma once
// The sweep directory (docs/cluster.md): runs.csv and melts.csv (read by the Snakefile), one
// effective configuration per run, the plan sweep.json and a copy of the sweep file. A run
// directory started with another configuration is refused, never silently reused.
#include <filesystem>
#include <string>

#include "sweep_plan.hpp"

namespace granshear::apps::sweep {

// Absolute, normalised, without a trailing separator ("DIR/." and "DIR/" give "DIR").
fs::path normal_directory(const fs::path& p);

// status.json's state of a run directory, "interrupted" for a checkpoint without status,
// "not started", or "unknown".
std::string run_state(const fs::path& run_dir);

struct WriteCounts {
  int finished = 0, resumable = 0, fresh = 0;
};
WriteCounts write_sweep_directory(const Plan& plan, const fs::path& dir);

}  // namespace granshear::apps::sweep
