#pragma once
// The plan of a sweep: every run (and shared melt) with its id, seed, resources and effective
// configuration, each validated by the run's own validator (io::config_from_table) before
// anything runs, and with [production] the lengths chosen from the theory at its point.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "sweep_spec.hpp"

namespace granshear::apps::sweep {

struct Run {
  std::string id;
  std::int64_t N = 0;
  double density = 0, alpha = 0;
  std::int64_t replica = 0;
  std::uint64_t seed = 0;
  Resources resources;
  io::RunConfig config;
  std::string melt;  // id of the shared melt it starts from ([melt] reuse), else empty
  // The theory at (N, density, alpha) and the melt's temperature, and the lengths chosen from it
  // ([production]); NaN where not computed.
  double growth_rate = NAN, k1 = NAN, nu = NAN, growth_time = NAN, liftup_time = NAN;
  double production_time = NAN, every_time = NAN, N_c = NAN;
  double est_collisions = NAN;  // production collisions at the melt's temperature
};

// A melt shared by every alpha of one (N, density, replica).
struct Melt {
  std::string id;
  std::int64_t N = 0;
  double density = 0;
  std::int64_t replica = 0;
  std::uint64_t seed = 0;
  Resources resources;
  io::RunConfig config;
  std::string final_snapshot;  // absolute path of the melt's final XYZ snapshot
  double est_collisions = NAN;
};

struct Plan {
  SweepSpec spec;
  std::string stage_name;
  std::size_t stage_index = 0;
  std::uint64_t base_seed = 0;
  int dimension = 3;  // the base configuration's system.dimension (2: hard disks)
  std::vector<Run> runs;
  std::vector<Melt> melts;
};

// Throws SweepError naming the run and the key when a run's configuration is not valid.
Plan make_plan(const SweepSpec& spec, const fs::path& sweep_dir);

}  // namespace granshear::apps::sweep
