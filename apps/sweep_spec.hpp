#pragma once
// The sweep file (docs/cluster.md, docs/sweeps.md): what to vary, the runs' resources, shared
// melts and production lengths from the theory, read and checked key by key (SweepError).
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sweep_resources.hpp"

namespace granshear::apps::sweep {

namespace fs = std::filesystem;

struct Point {
  std::optional<std::int64_t> N;
  std::string N_key;  // where N was given ("grid.N[2]", "point[0].N")
  std::optional<double> density, alpha;
  std::vector<std::int64_t> replicas;
  ResourceOverride resources;
  std::string origin;  // "grid" or "point[3]"
  std::string at;      // " (at file:line:col)" of its table in the sweep file
};

struct ResourceRule {
  std::vector<std::int64_t> N;
  std::vector<double> alpha, density;
  ResourceOverride resources;
  bool matches(std::int64_t n, double d, double a) const {
    auto in = [](const auto& v, auto x) {
      return v.empty() || std::find(v.begin(), v.end(), x) != v.end();
    };
    return in(N, n) && in(density, d) && in(alpha, a);
  }
};

// [melt]: one melt per (N, density, replica), reused by every alpha of that replica.
struct MeltSpec {
  bool reuse = false;
  std::string reuse_at;  // " (at file:line:col)" of melt.reuse, for messages
  std::optional<double> collisions_per_particle;  // replaces the melt stage's collisions
};

// [production]: the production length and sampling in units of the physics, from the theory at
// each run's (N, density, alpha) and the melt's temperature (docs/sweeps.md).
struct ProductionSpec {
  bool set = false;
  double growth_times = 5;       // at least this many 1 / |Re lambda(k1)|
  double liftup_times = 2;       // at least this many lift-up times 1 / (nu k1^2)
  double min_time = 0;           // and at least this long
  double max_time = 2000;        // at most this long (growth times diverge at the boundary)
  double samples_per_time = 10;  // samples per shorter of the two times
  std::int64_t min_samples = 200;
  std::int64_t max_samples = 4000;
};

struct SweepSpec {
  MeltSpec melt;
  ProductionSpec production;
  fs::path file;  // absolute
  std::string text;
  fs::path base;                         // absolute
  std::optional<std::string> stage_key;  // as given (name or index)
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  std::vector<Point> points;
  Resources resources;
  std::vector<ResourceRule> rules;
};

SweepSpec read_sweep_file(const fs::path& path);

}  // namespace granshear::apps::sweep
