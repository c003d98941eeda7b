// granshear sweep SWEEP.toml [--out DIR] [--cores N] [--profile PROFILE] [--dry-run] [--unlock]
// granshear sweep --aggregate DIR [--report OUT]
//
// Many runs over alpha, N, density and seeds (issue 7), executed by Snakemake with the shipped
// workflow/Snakefile, locally (--cores) or on a cluster (--profile slurm). This command
//   1. reads and validates SWEEP.toml (format: docs/cluster.md, docs/sweeps.md) and every run
//      configuration it implies (the base configuration with the sweep's overrides, through
//      io::config_from_table); with [melt] reuse, one melt per (N, density, replica) whose final
//      snapshot starts every alpha of that replica; with [production], production lengths and
//      sampling intervals from the theory at each run's point,
//   2. writes DIR/runs.csv (the run table), melts.csv, DIR/configs/<id>.toml (effective
//      configurations), DIR/sweep.json (the plan) and a copy of the sweep file,
//   3. runs `snakemake --snakefile <repo>/workflow/Snakefile --directory DIR --config
//      granshear=<this executable>` which starts, resumes or skips each melt and run and calls
//   4. `granshear sweep --aggregate DIR`: every finished run analysed with the reproduction's rule
//      (analysis::analyse_run) and the theory at its point into DIR/analysis.json; the tables
//      (sweep.csv, ensemble.csv with means and standard errors, boundary.csv, ...), report.md and
//      the plots are written from it by python/granshear/sweep_aggregate.py.
//
// Run ids are N<N>_n<density>_a<alpha>_r<replica>, numbers in their shortest round-trip decimal
// form (N500_n0.25_a0.7_r1). The seed of a run is derived from the base seed and the run's
// parameters (derive_seed below; documented in docs/cluster.md), so adding points to a sweep
// never changes the seeds, ids or results of the runs already in it.
//
// Exit status: 0 success; 2 invalid sweep file, run configuration or arguments; 1 snakemake or
// the aggregate failed; 128 + signal when stopped by SIGINT / SIGTERM (forwarded to snakemake and
// the runs, which write checkpoints; the same command continues).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "child_process.hpp"
#include "commands.hpp"
#include "granshear/version.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "io/number_format.hpp"
#include "observables/verdict.hpp"
#include "python_runner.hpp"
#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/stability.hpp"
#include "theory/uniform_shear.hpp"

#ifndef GRANSHEAR_PYTHON_DIR
#define GRANSHEAR_PYTHON_DIR "python"
#endif

extern char** environ;

namespace granshear::apps {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr int kUsageExit = 2;

// ------------------------------------------------------------------------------------------------
// Errors: every problem with the sweep file names the key, the value and what is allowed.

class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string where(const toml::node& n) {
  const toml::source_region& s = n.source();
  if (s.begin.line == 0) return "";
  std::string file = s.path ? *s.path : std::string("<sweep>");
  return " (at " + file + ":" + std::to_string(s.begin.line) + ":" +
         std::to_string(s.begin.column) + ")";
}

std::string describe(const toml::node& n) {
  if (auto s = n.value_exact<std::string>()) return "string '" + *s + "'";
  if (auto i = n.value_exact<std::int64_t>()) return "integer " + std::to_string(*i);
  if (auto d = n.value_exact<double>()) return "number " + io::format_shortest(*d);
  if (auto b = n.value_exact<bool>()) return std::string("boolean ") + (*b ? "true" : "false");
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a date/time";
}

[[noreturn]] void fail(const std::string& message, const toml::node* at = nullptr) {
  throw SweepError("sweep: " + message + (at ? where(*at) : ""));
}

std::string join(const std::vector<std::string>& v) {
  return io::join_keys(v);
}

void check_keys(const toml::table& t, const std::string& section,
                const std::vector<std::string>& allowed) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::string hint = io::did_you_mean(key, allowed);
    fail("unknown key '" + (section.empty() ? key : section + "." + key) + "'; allowed keys in " +
             (section.empty() ? std::string("the sweep file") : "[" + section + "]") + ": " +
             join(allowed) + hint,
         &v);
  }
}

double number_value(const toml::node& n, const std::string& key) {
  if (auto i = n.value_exact<std::int64_t>()) return static_cast<double>(*i);
  if (auto d = n.value_exact<double>()) {
    if (!std::isfinite(*d)) fail(key + " = " + io::format_shortest(*d) + " must be finite", &n);
    return *d;
  }
  fail(key + " must be a number, got " + describe(n), &n);
}

std::int64_t integer_value(const toml::node& n, const std::string& key) {
  if (auto i = n.value_exact<std::int64_t>()) return *i;
  if (auto d = n.value_exact<double>()) {
    if (std::isfinite(*d) && *d == std::floor(*d) && std::fabs(*d) < 9.0e15) {
      return static_cast<std::int64_t>(*d);
    }
    fail(key + " = " + io::format_shortest(*d) + " must be a whole number", &n);
  }
  fail(key + " must be an integer, got " + describe(n), &n);
}

// A value or an array of values (grid axes, selectors): the nodes with their display keys.
std::vector<std::pair<const toml::node*, std::string>> value_list(const toml::node& n,
                                                                  const std::string& key) {
  std::vector<std::pair<const toml::node*, std::string>> out;
  if (const toml::array* a = n.as_array()) {
    if (a->empty()) fail(key + " is an empty array; give at least one value", &n);
    for (std::size_t k = 0; k < a->size(); ++k) {
      out.emplace_back(a->get(k), key + "[" + std::to_string(k) + "]");
    }
  } else {
    out.emplace_back(&n, key);
  }
  return out;
}

double alpha_value(const toml::node& n, const std::string& key) {
  const double a = number_value(n, key);
  if (!(a > 0 && a <= 1)) {
    fail(key + " = " + io::format_shortest(a) + " is out of range: must be in (0, 1]", &n);
  }
  return a;
}

double density_value(const toml::node& n, const std::string& key) {
  const double d = number_value(n, key);
  if (!(d > 0 && d <= io::kMaxDensity)) {
    fail(key + " = " + io::format_shortest(d) + " is out of range: must be in (0, " +
             io::format_shortest(io::kMaxDensity) + "]",
         &n);
  }
  return d;
}

std::int64_t particles_value(const toml::node& n, const std::string& key) {
  const std::int64_t v = integer_value(n, key);
  if (v <= 0 || v > 2147483647) {
    fail(key + " = " + std::to_string(v) + " is out of range: must be in 1 .. 2147483647", &n);
  }
  return v;
}

// seeds = 3 (replicas 1, 2, 3) or seeds = [1, 2, 5] (these replica numbers).
std::vector<std::int64_t> seeds_value(const toml::node& n, const std::string& key) {
  std::vector<std::int64_t> out;
  if (const toml::array* a = n.as_array()) {
    if (a->empty()) fail(key + " is an empty array; give replica numbers, e.g. [1, 2, 3]", &n);
    for (std::size_t k = 0; k < a->size(); ++k) {
      const std::string kk = key + "[" + std::to_string(k) + "]";
      const std::int64_t r = integer_value(*a->get(k), kk);
      if (r < 0) fail(kk + " = " + std::to_string(r) + " must be >= 0", a->get(k));
      if (std::find(out.begin(), out.end(), r) != out.end()) {
        fail(kk + " = " + std::to_string(r) + " repeats an earlier replica number", a->get(k));
      }
      out.push_back(r);
    }
    return out;
  }
  const std::int64_t count = integer_value(n, key);
  if (count < 1 || count > 100000) {
    fail(key + " = " + std::to_string(count) +
             " is out of range: give a number of replicas in 1 .. 100000, or an array of replica "
             "numbers",
         &n);
  }
  for (std::int64_t r = 1; r <= count; ++r) out.push_back(r);
  return out;
}

// ------------------------------------------------------------------------------------------------
// Resources per run (Slurm: --cpus-per-task, --mem, --time).

struct Resources {
  int cores = 1;
  std::int64_t mem_mb = 1000;
  std::int64_t runtime_min = 60;
};

struct ResourceOverride {
  std::optional<int> cores;
  std::optional<std::int64_t> mem_mb, runtime_min;
  void apply(Resources& r) const {
    if (cores) r.cores = *cores;
    if (mem_mb) r.mem_mb = *mem_mb;
    if (runtime_min) r.runtime_min = *runtime_min;
  }
};

int cores_value(const toml::node& n, const std::string& key) {
  const std::int64_t c = integer_value(n, key);
  if (c < 1 || c > 4096) {
    fail(key + " = " + std::to_string(c) + " is out of range: must be in 1 .. 4096", &n);
  }
  return static_cast<int>(c);
}

// "500M", "4G", "1.5G", "2048" (MB) or an integer (MB). Units as Slurm: K, M, G, T = 1024^k bytes.
std::int64_t memory_value(const toml::node& n, const std::string& key) {
  const std::string allowed =
      "give megabytes as an integer (4000) or a string with a unit K, M, G or T (\"500M\", "
      "\"4G\")";
  double mb = 0;
  if (auto s = n.value_exact<std::string>()) {
    std::string t = *s;
    t.erase(std::remove_if(t.begin(), t.end(),
                           [](char c) { return std::isspace(static_cast<unsigned char>(c)); }),
            t.end());
    std::string unit;
    while (!t.empty() && std::isalpha(static_cast<unsigned char>(t.back()))) {
      unit.insert(unit.begin(),
                  static_cast<char>(std::toupper(static_cast<unsigned char>(t.back()))));
      t.pop_back();
    }
    if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();
    if (unit.size() > 1 && unit.back() == 'I') unit.pop_back();
    const auto v = io::parse_double(t);
    double scale = 0;
    if (unit.empty() || unit == "M")
      scale = 1;
    else if (unit == "K")
      scale = 1.0 / 1024;
    else if (unit == "G")
      scale = 1024;
    else if (unit == "T")
      scale = 1024.0 * 1024;
    if (!v || !std::isfinite(*v) || scale == 0)
      fail(key + " = '" + *s + "' is not a memory size: " + allowed, &n);
    mb = *v * scale;
  } else if (n.is_number()) {
    mb = number_value(n, key);
  } else {
    fail(key + " must be a memory size, got " + describe(n) + ": " + allowed, &n);
  }
  if (!(mb >= 1) || mb > 1.0e9) {
    fail(key + " = " + describe(n).substr(describe(n).find(' ') + 1) +
             " is out of range: must be at least 1 MB (and below 1 PB)",
         &n);
  }
  return static_cast<std::int64_t>(std::ceil(mb));
}

// Slurm time formats: "MM", "MM:SS", "HH:MM:SS", "D-HH", "D-HH:MM", "D-HH:MM:SS", or an integer
// number of minutes. Returned in whole minutes (rounded up).
std::int64_t time_value(const toml::node& n, const std::string& key) {
  const std::string allowed =
      "give minutes as an integer (90) or a Slurm time string (\"01:30:00\", \"2-00:00:00\", "
      "\"45\")";
  double seconds = 0;
  if (auto s = n.value_exact<std::string>()) {
    const std::string& t = *s;
    auto bad = [&]() { fail(key + " = '" + t + "' is not a time: " + allowed, &n); };
    std::string rest = t;
    double days = 0;
    const std::size_t dash = rest.find('-');
    const bool has_days = dash != std::string::npos;
    if (has_days) {
      const auto d = io::parse_int<std::int64_t>(rest.substr(0, dash));
      if (!d || *d < 0) bad();
      days = static_cast<double>(*d);
      rest = rest.substr(dash + 1);
    }
    std::vector<double> f;
    for (std::size_t pos = 0;;) {
      const std::size_t c = rest.find(':', pos);
      const auto v = io::parse_int<std::int64_t>(
          rest.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
      if (!v || *v < 0) bad();
      f.push_back(static_cast<double>(*v));
      if (c == std::string::npos) break;
      pos = c + 1;
    }
    if (f.size() > 3) bad();
    if (has_days) {  // D-HH, D-HH:MM, D-HH:MM:SS
      seconds =
          days * 86400 + f[0] * 3600 + (f.size() > 1 ? f[1] * 60 : 0) + (f.size() > 2 ? f[2] : 0);
    } else if (f.size() == 1) {  // MM
      seconds = f[0] * 60;
    } else if (f.size() == 2) {  // MM:SS
      seconds = f[0] * 60 + f[1];
    } else {  // HH:MM:SS
      seconds = f[0] * 3600 + f[1] * 60 + f[2];
    }
  } else if (n.is_number()) {
    seconds = 60 * number_value(n, key);
  } else {
    fail(key + " must be a time, got " + describe(n) + ": " + allowed, &n);
  }
  if (!(seconds >= 1)) fail(key + " is out of range: must be at least one second", &n);
  return static_cast<std::int64_t>(std::ceil(seconds / 60.0));
}

std::string slurm_time(std::int64_t minutes) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld-%02lld:%02lld:00", static_cast<long long>(minutes / 1440),
                static_cast<long long>(minutes % 1440 / 60), static_cast<long long>(minutes % 60));
  return buf;
}

ResourceOverride resource_keys(const toml::table& t, const std::string& section) {
  ResourceOverride o;
  if (const toml::node* n = t.get("cores")) o.cores = cores_value(*n, section + ".cores");
  if (const toml::node* n = t.get("memory")) o.mem_mb = memory_value(*n, section + ".memory");
  if (const toml::node* n = t.get("time")) o.runtime_min = time_value(*n, section + ".time");
  return o;
}

// ------------------------------------------------------------------------------------------------
// The sweep file.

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

SweepSpec read_sweep_file(const fs::path& path) {
  SweepSpec s;
  s.file = fs::absolute(path).lexically_normal();
  try {
    s.text = io::read_file(s.file);
  } catch (const std::exception& e) {
    throw SweepError(std::string("sweep: cannot read the sweep file: ") + e.what());
  }
  toml::table root;
  try {
    root = toml::parse(s.text, path.string());
  } catch (const toml::parse_error& e) {
    throw SweepError("sweep: " + path.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) +
                     ": syntax error: " + std::string(e.description()));
  }
  check_keys(root, "", {"sweep", "grid", "point", "resources", "melt", "production"});

  const toml::table* sw = root["sweep"].as_table();
  if (!sw) {
    fail(
        "the sweep file needs a [sweep] table with base = \"<run configuration>\" (see "
        "docs/cluster.md)");
  }
  check_keys(*sw, "sweep", {"base", "stage", "seed", "set"});
  const toml::node* base = sw->get("base");
  if (!base)
    fail(
        "sweep.base is required: the run configuration the sweep varies (a path relative to the "
        "sweep file)",
        sw);
  auto base_path = base->value_exact<std::string>();
  if (!base_path || base_path->empty())
    fail("sweep.base must be the path of a run configuration, got " + describe(*base), base);
  s.base = fs::path(*base_path);
  if (s.base.is_relative()) s.base = (s.file.parent_path() / s.base).lexically_normal();
  if (!fs::is_regular_file(s.base)) {
    fail("sweep.base = '" + *base_path + "': no such file " + s.base.string(), base);
  }
  if (const toml::node* st = sw->get("stage")) {
    if (auto name = st->value_exact<std::string>()) {
      s.stage_key = *name;
    } else if (auto idx = st->value_exact<std::int64_t>()) {
      if (*idx < 0)
        fail("sweep.stage = " + std::to_string(*idx) +
                 " must be a stage name or a 0-based index >= 0",
             st);
      s.stage_key = std::to_string(*idx);
    } else {
      fail("sweep.stage must be a stage name or 0-based index, got " + describe(*st), st);
    }
  }
  if (const toml::node* sd = sw->get("seed")) {
    const std::int64_t v = integer_value(*sd, "sweep.seed");
    if (v < 0) fail("sweep.seed = " + std::to_string(v) + " must be >= 0", sd);
    s.seed = static_cast<std::uint64_t>(v);
  }
  if (const toml::node* set = sw->get("set")) {
    const toml::array* a = set->as_array();
    if (!a) fail("sweep.set must be an array of \"key=value\" strings, got " + describe(*set), set);
    for (std::size_t k = 0; k < a->size(); ++k) {
      auto v = a->get(k)->value_exact<std::string>();
      if (!v)
        fail("sweep.set[" + std::to_string(k) + "] must be a \"key=value\" string, got " +
                 describe(*a->get(k)),
             a->get(k));
      s.sets.push_back(*v);
    }
  }

  std::vector<std::int64_t> default_replicas{1};
  const toml::table* grid = root["grid"].as_table();
  if (root.get("grid") && !grid) fail("grid must be a table ([grid])", root.get("grid"));
  if (grid) {
    check_keys(*grid, "grid", {"alpha", "N", "density", "seeds"});
    std::vector<std::optional<double>> alphas{std::nullopt}, densities{std::nullopt};
    std::vector<std::optional<std::int64_t>> ns{std::nullopt};
    if (const toml::node* n = grid->get("alpha")) {
      alphas.clear();
      for (const auto& [node, key] : value_list(*n, "grid.alpha")) {
        const double a = alpha_value(*node, key);
        if (std::find(alphas.begin(), alphas.end(), a) != alphas.end())
          fail(key + " = " + io::format_shortest(a) + " repeats an earlier value", node);
        alphas.push_back(a);
      }
    }
    if (const toml::node* n = grid->get("N")) {
      ns.clear();
      for (const auto& [node, key] : value_list(*n, "grid.N")) {
        const std::int64_t v = particles_value(*node, key);
        if (std::find(ns.begin(), ns.end(), v) != ns.end())
          fail(key + " = " + std::to_string(v) + " repeats an earlier value", node);
        ns.push_back(v);
      }
    }
    if (const toml::node* n = grid->get("density")) {
      densities.clear();
      for (const auto& [node, key] : value_list(*n, "grid.density")) {
        const double d = density_value(*node, key);
        if (std::find(densities.begin(), densities.end(), d) != densities.end())
          fail(key + " = " + io::format_shortest(d) + " repeats an earlier value", node);
        densities.push_back(d);
      }
    }
    if (const toml::node* n = grid->get("seeds")) default_replicas = seeds_value(*n, "grid.seeds");
    for (const auto& d : densities) {
      for (std::size_t in = 0; in < ns.size(); ++in) {
        const auto& n = ns[in];
        for (const auto& a : alphas) {
          Point p;
          p.N = n;
          p.N_key = "grid.N" + (grid->get("N") && grid->get("N")->is_array()
                                    ? "[" + std::to_string(in) + "]"
                                    : std::string());
          p.density = d;
          p.alpha = a;
          p.replicas = default_replicas;
          p.origin = "grid";
          p.at = where(*grid);
          s.points.push_back(p);
        }
      }
    }
  }
  if (const toml::node* pts = root.get("point")) {
    const toml::array* a = pts->as_array();
    if (!a || !a->is_array_of_tables()) fail("point must be an array of tables ([[point]])", pts);
    for (std::size_t k = 0; k < a->size(); ++k) {
      const toml::table& t = *a->get(k)->as_table();
      const std::string sec = "point[" + std::to_string(k) + "]";
      check_keys(t, sec, {"alpha", "N", "density", "seeds", "cores", "memory", "time"});
      // alpha, N and density: a value or an array of values (every combination).
      std::vector<std::optional<double>> alphas{std::nullopt}, densities{std::nullopt};
      std::vector<std::pair<std::optional<std::int64_t>, std::string>> ns{{std::nullopt, ""}};
      if (const toml::node* n = t.get("alpha")) {
        alphas.clear();
        for (const auto& [node, key] : value_list(*n, sec + ".alpha")) {
          const double v = alpha_value(*node, key);
          if (std::find(alphas.begin(), alphas.end(), v) != alphas.end())
            fail(key + " = " + io::format_shortest(v) + " repeats an earlier value", node);
          alphas.push_back(v);
        }
      }
      if (const toml::node* n = t.get("N")) {
        ns.clear();
        for (const auto& [node, key] : value_list(*n, sec + ".N")) {
          const std::int64_t v = particles_value(*node, key);
          for (const auto& e : ns)
            if (e.first == v)
              fail(key + " = " + std::to_string(v) + " repeats an earlier value", node);
          ns.emplace_back(v, key);
        }
      }
      if (const toml::node* n = t.get("density")) {
        densities.clear();
        for (const auto& [node, key] : value_list(*n, sec + ".density")) {
          const double v = density_value(*node, key);
          if (std::find(densities.begin(), densities.end(), v) != densities.end())
            fail(key + " = " + io::format_shortest(v) + " repeats an earlier value", node);
          densities.push_back(v);
        }
      }
      const std::vector<std::int64_t> replicas =
          t.get("seeds") ? seeds_value(*t.get("seeds"), sec + ".seeds") : default_replicas;
      const ResourceOverride res = resource_keys(t, sec);
      for (const auto& d : densities) {
        for (const auto& [n, nkey] : ns) {
          for (const auto& al : alphas) {
            Point p;
            p.origin = sec;
            p.at = where(t);
            p.alpha = al;
            p.N = n;
            p.N_key = nkey;
            p.density = d;
            p.replicas = replicas;
            p.resources = res;
            s.points.push_back(p);
          }
        }
      }
    }
  }
  if (!grid && !root.get("point")) {
    fail(
        "the sweep file lists no runs: give a [grid] (alpha, N, density, seeds) or [[point]] "
        "tables (see docs/cluster.md)");
  }

  if (const toml::node* m = root.get("melt")) {
    const toml::table* t = m->as_table();
    if (!t) fail("melt must be a table ([melt])", m);
    check_keys(*t, "melt", {"reuse", "collisions_per_particle"});
    if (const toml::node* n = t->get("reuse")) {
      auto b = n->value_exact<bool>();
      if (!b) fail("melt.reuse must be true or false, got " + describe(*n), n);
      s.melt.reuse = *b;
    }
    if (const toml::node* n = t->get("collisions_per_particle")) {
      const double c = number_value(*n, "melt.collisions_per_particle");
      if (!(c > 0 && c <= 1e9))
        fail("melt.collisions_per_particle = " + io::format_shortest(c) +
                 " is out of range: must be in (0, 1e9]",
             n);
      s.melt.collisions_per_particle = c;
    }
  }
  if (const toml::node* pr = root.get("production")) {
    const toml::table* t = pr->as_table();
    if (!t) fail("production must be a table ([production])", pr);
    check_keys(*t, "production",
               {"growth_times", "liftup_times", "min_time", "max_time", "samples_per_time",
                "min_samples", "max_samples"});
    ProductionSpec& ps = s.production;
    ps.set = true;
    auto positive = [&](const char* key, double& out, bool zero_ok) {
      const toml::node* n = t->get(key);
      if (!n) return;
      const std::string k = std::string("production.") + key;
      const double v = number_value(*n, k);
      if (!(zero_ok ? v >= 0 : v > 0) || v > 1e12)
        fail(k + " = " + io::format_shortest(v) + " is out of range: must be " +
                 (zero_ok ? ">= 0" : "> 0") + " (and at most 1e12)",
             n);
      out = v;
    };
    positive("growth_times", ps.growth_times, true);
    positive("liftup_times", ps.liftup_times, true);
    positive("min_time", ps.min_time, true);
    positive("max_time", ps.max_time, false);
    positive("samples_per_time", ps.samples_per_time, false);
    if (const toml::node* n = t->get("min_samples")) {
      ps.min_samples = integer_value(*n, "production.min_samples");
      if (ps.min_samples < 1 || ps.min_samples > 100000000)
        fail("production.min_samples = " + std::to_string(ps.min_samples) +
                 " is out of range: must be in 1 .. 1e8",
             n);
    }
    if (const toml::node* n = t->get("max_samples")) {
      ps.max_samples = integer_value(*n, "production.max_samples");
      if (ps.max_samples < 1 || ps.max_samples > 100000000)
        fail("production.max_samples = " + std::to_string(ps.max_samples) +
                 " is out of range: must be in 1 .. 1e8",
             n);
    }
    if (ps.min_samples > ps.max_samples)
      fail("production.min_samples = " + std::to_string(ps.min_samples) +
               " exceeds production.max_samples = " + std::to_string(ps.max_samples),
           pr);
    if (ps.growth_times == 0 && ps.liftup_times == 0 && ps.min_time == 0)
      fail("[production] gives no length: set growth_times, liftup_times or min_time > 0", pr);
    if (ps.min_time > ps.max_time)
      fail("production.min_time = " + io::format_shortest(ps.min_time) +
               " exceeds production.max_time = " + io::format_shortest(ps.max_time),
           pr);
  }

  if (const toml::node* r = root.get("resources")) {
    const toml::table* t = r->as_table();
    if (!t) fail("resources must be a table ([resources])", r);
    check_keys(*t, "resources", {"cores", "memory", "time", "when"});
    resource_keys(*t, "resources").apply(s.resources);
    if (const toml::node* w = t->get("when")) {
      const toml::array* a = w->as_array();
      if (!a || !a->is_array_of_tables())
        fail("resources.when must be an array of tables ([[resources.when]])", w);
      for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table& wt = *a->get(k)->as_table();
        const std::string sec = "resources.when[" + std::to_string(k) + "]";
        check_keys(wt, sec, {"N", "alpha", "density", "cores", "memory", "time"});
        ResourceRule rule;
        if (const toml::node* n = wt.get("N")) {
          for (const auto& [node, key] : value_list(*n, sec + ".N"))
            rule.N.push_back(particles_value(*node, key));
        }
        if (const toml::node* n = wt.get("alpha")) {
          for (const auto& [node, key] : value_list(*n, sec + ".alpha"))
            rule.alpha.push_back(alpha_value(*node, key));
        }
        if (const toml::node* n = wt.get("density")) {
          for (const auto& [node, key] : value_list(*n, sec + ".density"))
            rule.density.push_back(density_value(*node, key));
        }
        rule.resources = resource_keys(wt, sec);
        if (!rule.resources.cores && !rule.resources.mem_mb && !rule.resources.runtime_min) {
          fail(sec + " sets no resource: give cores, memory or time", &wt);
        }
        s.rules.push_back(rule);
      }
    }
  }
  return s;
}

// ------------------------------------------------------------------------------------------------
// Derived seeds.

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001B3ull;
  }
  return h;
}

// The run's parameters as text: the key of the seed and (with other separators) of the run id.
std::string point_key(std::int64_t N, double density, double alpha, std::int64_t replica) {
  return "N=" + std::to_string(N) + ",density=" + io::format_shortest(density) +
         ",alpha=" + io::format_shortest(alpha) + ",replica=" + std::to_string(replica);
}

// seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(key)) mod 2^53, key = point_key(...).
// Deterministic, independent of the order of the points and of the other points of the sweep;
// distinct seeds are checked for the whole table (a coincidence, probability ~ runs^2 / 2^54,
// stops the sweep with an error). 2^53: exact in JSON readers and doubles.
constexpr const char* kSeedRule =
    "seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(\"N=<N>,density=<density>,alpha=<alpha>,"
    "replica=<replica>\")) mod 2^53, numbers in shortest round-trip decimal form";

std::uint64_t derive_seed(std::uint64_t base_seed, std::int64_t N, double density, double alpha,
                          std::int64_t replica) {
  return splitmix64(splitmix64(base_seed) ^ fnv1a64(point_key(N, density, alpha, replica))) &
         ((std::uint64_t{1} << 53) - 1);
}

std::uint64_t derive_melt_seed(std::uint64_t base_seed, std::int64_t N, double density,
                               std::int64_t replica) {
  const std::string key = "N=" + std::to_string(N) + ",density=" + io::format_shortest(density) +
                          ",replica=" + std::to_string(replica);
  return splitmix64(splitmix64(base_seed) ^ fnv1a64(key)) & ((std::uint64_t{1} << 53) - 1);
}

std::string run_id(std::int64_t N, double density, double alpha, std::int64_t replica) {
  return "N" + std::to_string(N) + "_n" + io::format_shortest(density) + "_a" +
         io::format_shortest(alpha) + "_r" + std::to_string(replica);
}

// ------------------------------------------------------------------------------------------------
// The run table.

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
  std::vector<Run> runs;
  std::vector<Melt> melts;
};

// Collisions per unit time of N grains at density n and temperature T (Enskog, Carnahan-Starling
// contact value): N / 2 * 4 sqrt(pi) n chi sqrt(T) (sigma = 1).
double collision_rate(double N, double density, double T) {
  const double phi = std::numbers::pi * density / 6.0;
  const double chi = (1.0 - phi / 2.0) / std::pow(1.0 - phi, 3);
  return 0.5 * N * 4.0 * std::sqrt(std::numbers::pi) * density * chi * std::sqrt(T);
}

bool is_fcc_number(std::int64_t N) {
  if (N <= 0 || N % 4 != 0) return false;
  const auto m = static_cast<std::int64_t>(std::llround(std::cbrt(static_cast<double>(N / 4))));
  for (std::int64_t k = std::max<std::int64_t>(1, m - 1); k <= m + 1; ++k)
    if (4 * k * k * k == N) return true;
  return false;
}

std::string fcc_neighbours(std::int64_t N) {
  std::int64_t m = 1;
  while (4 * (m + 1) * (m + 1) * (m + 1) <= N) ++m;
  std::string s = "nearest valid values: ";
  if (4 * m * m * m < N)
    s += std::to_string(4 * m * m * m) + " (M = " + std::to_string(m) + ") and ";
  return s + std::to_string(4 * (m + 1) * (m + 1) * (m + 1)) + " (M = " + std::to_string(m + 1) +
         ")";
}

std::string melt_id(std::int64_t N, double density, std::int64_t replica) {
  return "N" + std::to_string(N) + "_n" + io::format_shortest(density) + "_r" +
         std::to_string(replica);
}

// seed of a shared melt: the rule of derive_seed without alpha (key "N=<N>,density=<density>,
// replica=<replica>"), so that every alpha of one replica starts from the same melt.
constexpr const char* kMeltSeedRule =
    "with [melt] reuse: seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(\"N=<N>,density="
    "<density>,replica=<replica>\")) mod 2^53, shared by every alpha of that replica";

toml::table* stage_table(toml::table& root, std::size_t index) {
  toml::array* a = root["stage"].as_array();
  return a && index < a->size() ? a->get(index)->as_table() : nullptr;
}

Plan make_plan(const SweepSpec& spec, const fs::path& sweep_dir) {
  Plan plan;
  plan.spec = spec;
  toml::table base_root;
  try {
    base_root = toml::parse_file(spec.base.string());
  } catch (const toml::parse_error& e) {
    throw SweepError("sweep: base configuration " + spec.base.string() + ":" +
                     std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) +
                     ": syntax error: " + std::string(e.description()));
  }
  for (std::size_t k = 0; k < spec.sets.size(); ++k) {
    try {
      io::apply_override(base_root, spec.sets[k]);
    } catch (const io::ConfigError& e) {
      throw SweepError("sweep: sweep.set[" + std::to_string(k) + "]: " + e.what());
    }
  }
  const fs::path base_dir = spec.base.parent_path();
  io::RunConfig base;
  try {
    base = io::config_from_table(base_root, spec.base.string(), base_dir);
  } catch (const io::ConfigError& e) {
    throw SweepError(
        std::string("sweep: the base configuration (with sweep.set applied) is not valid: ") +
        e.what());
  }
  // The stage alpha applies to.
  if (spec.stage_key) {
    if (auto i = base.find_stage(*spec.stage_key)) {
      plan.stage_index = *i;
    } else if (auto idx = io::parse_int<std::size_t>(*spec.stage_key);
               idx && *idx < base.stages.size()) {
      plan.stage_index = *idx;
    } else {
      std::vector<std::string> names;
      for (const auto& st : base.stages) names.push_back("'" + st.name + "'");
      fail("sweep.stage = '" + *spec.stage_key + "' is not a stage of " + spec.base.string() +
           "; its stages are " + join(names) + " (or 0-based indices 0 .. " +
           std::to_string(base.stages.size() - 1) + ")");
    }
  } else {
    plan.stage_index = base.stages.size() - 1;
  }
  plan.stage_name = base.stages[plan.stage_index].name;
  plan.base_seed = spec.seed ? *spec.seed : base.system.seed;

  if (spec.melt.reuse && plan.stage_index == 0) {
    fail("[melt] reuse = true needs a melt: the stages before sweep.stage ('" + plan.stage_name +
         "' is the first stage of " + spec.base.string() + ")");
  }
  if (spec.melt.collisions_per_particle && plan.stage_index != 1) {
    fail("melt.collisions_per_particle needs exactly one stage before sweep.stage (the melt); " +
         spec.base.string() + " has " + std::to_string(plan.stage_index));
  }
  for (std::size_t k = 0; spec.melt.reuse && k < plan.stage_index; ++k) {
    if (base.stages[k].alpha != 1.0 || base.stages[k].shear_rate.energy_balance ||
        base.stages[k].shear_rate.value != 0) {
      fail("[melt] reuse = true: stage '" + base.stages[k].name +
           "' before sweep.stage is not an "
           "elastic, unsheared melt (alpha = 1, shear_rate = 0); a shared melt must not depend "
           "on what the sweep varies");
    }
  }
  const double melt_T = base.system.temperature;
  std::map<std::string, std::size_t> melt_index;  // melt id -> plan.melts index

  std::map<std::string, std::string> seen;  // id -> origin
  std::map<std::uint64_t, std::string> seeds;
  for (const Point& p : spec.points) {
    if (!p.N && !base.system.N) {
      fail(p.origin +
           ": N is not known (the base configuration takes N from system.init_file); give N in "
           "the sweep file" +
           p.at);
    }
    const std::int64_t N = p.N ? *p.N : *base.system.N;
    double density = 0;
    if (p.density) {
      density = *p.density;
    } else if (base.system.density) {
      density = *base.system.density;
    } else if (base.system.box) {
      density = static_cast<double>(N) / std::pow(*base.system.box, 3);
    } else {
      fail(p.origin +
           ": the density is not known (the base configuration takes the box from "
           "system.init_file); give density in the sweep file" +
           p.at);
    }
    const double alpha = p.alpha ? *p.alpha : base.stages[plan.stage_index].alpha;
    if (!base.system.init_file && base.system.lattice == "fcc" && !is_fcc_number(N)) {
      fail((p.N_key.empty() ? std::string("the base configuration's system.N") : p.N_key) + " = " +
           std::to_string(N) + ": system.N = " + std::to_string(N) +
           " is not valid for lattice 'fcc': an fcc lattice holds N = 4 M^3 grains; " +
           fcc_neighbours(N) + p.at);
    }
    for (std::int64_t r : p.replicas) {
      Run run;
      run.id = run_id(N, density, alpha, r);
      run.N = N;
      run.density = density;
      run.alpha = alpha;
      run.replica = r;
      run.seed = spec.melt.reuse ? derive_melt_seed(plan.base_seed, N, density, r)
                                 : derive_seed(plan.base_seed, N, density, alpha, r);
      if (auto it = seen.find(run.id); it != seen.end()) {
        fail(p.origin + " (N = " + std::to_string(N) + ", density = " +
             io::format_shortest(density) + ", alpha = " + io::format_shortest(alpha) +
             ", replica " + std::to_string(r) + ") repeats a run of " + it->second + p.at);
      }
      seen[run.id] = p.origin;
      const std::string seed_owner = spec.melt.reuse ? melt_id(N, density, r) : run.id;
      if (auto it = seeds.find(run.seed); it != seeds.end() && it->second != seed_owner) {
        fail("runs " + it->second + " and " + seed_owner + " derive the same seed " +
             std::to_string(run.seed) + "; change sweep.seed");
      }
      seeds[run.seed] = seed_owner;
      run.resources = spec.resources;
      for (const ResourceRule& rule : spec.rules) {
        if (rule.matches(N, density, alpha)) rule.resources.apply(run.resources);
      }
      p.resources.apply(run.resources);

      // The effective configuration: base + sweep.set + this run's values.
      toml::table root = base_root;
      if (!root.get("system")) root.insert("system", toml::table{});
      toml::table* sys = root["system"].as_table();
      if (!sys) fail("the base configuration's system is not a table");
      if (p.N) sys->insert_or_assign("N", N);
      if (p.density) {
        sys->insert_or_assign("density", density);
        sys->erase("box");
      }
      sys->insert_or_assign("seed", static_cast<std::int64_t>(run.seed));
      if (p.alpha) stage_table(root, plan.stage_index)->insert_or_assign("alpha", alpha);
      if (spec.melt.collisions_per_particle) {
        stage_table(root, 0)->insert_or_assign(
            "collisions", static_cast<std::int64_t>(std::ceil(*spec.melt.collisions_per_particle *
                                                              static_cast<double>(N))));
        stage_table(root, 0)->erase("time");
      }
      if (spec.production.set) {
        // The theory at the melt's temperature (an elastic melt keeps it exactly).
        const ProductionSpec& ps = spec.production;
        try {
          const theory::StabilitySummary ss =
              theory::stability_summary(density, alpha, static_cast<double>(N), melt_T);
          const theory::LinearizedHydrodynamics op(density, melt_T, alpha);
          run.growth_rate = ss.growth_rate;
          run.k1 = ss.k_box;
          run.N_c = ss.N_c;
          run.nu = op.kinematic_viscosity();
        } catch (const std::exception& e) {
          fail(p.origin + ": no theory at N = " + std::to_string(N) + ", density = " +
               io::format_shortest(density) + ", alpha = " + io::format_shortest(alpha) +
               " for the [production] lengths: " + e.what() + p.at);
        }
        run.growth_time = 1.0 / std::fabs(run.growth_rate);
        run.liftup_time = 1.0 / (run.nu * run.k1 * run.k1);
        run.production_time = std::clamp(std::max({ps.growth_times * run.growth_time,
                                                   ps.liftup_times * run.liftup_time, ps.min_time}),
                                         ps.min_time, ps.max_time);
        run.every_time = std::min(run.growth_time, run.liftup_time) / ps.samples_per_time;
        run.every_time =
            std::min(run.every_time, run.production_time / static_cast<double>(ps.min_samples));
        run.every_time =
            std::max(run.every_time, run.production_time / static_cast<double>(ps.max_samples));
        run.est_collisions =
            collision_rate(static_cast<double>(N), density, melt_T) * run.production_time;
        toml::table* st = stage_table(root, plan.stage_index);
        st->erase("collisions");
        st->insert_or_assign("time", run.production_time);
        if (!root.get("output")) root.insert("output", toml::table{});
        toml::table* out = root["output"].as_table();
        if (!out) fail("the base configuration's output is not a table");
        out->erase("every_collisions");
        out->insert_or_assign("every_time", run.every_time);
      }
      if (spec.melt.reuse) {
        const std::string mid = melt_id(N, density, r);
        auto it = melt_index.find(mid);
        if (it == melt_index.end()) {
          // The melt: the stages before sweep.stage; the output samples by collisions (its
          // final snapshot is what matters).
          Melt m;
          m.id = mid;
          m.N = N;
          m.density = density;
          m.replica = r;
          m.seed = run.seed;
          m.resources = spec.resources;
          for (const ResourceRule& rule : spec.rules) {
            if (rule.matches(N, density, NAN)) rule.resources.apply(m.resources);
          }
          toml::table mroot = root;
          toml::array stages;
          for (std::size_t k = 0; k < plan.stage_index; ++k)
            stages.push_back(*stage_table(root, k));
          mroot.insert_or_assign("stage", std::move(stages));
          toml::table* mout = mroot["output"].as_table();
          if (!mout) {
            mroot.insert("output", toml::table{});
            mout = mroot["output"].as_table();
          }
          mout->insert_or_assign("xyz", true);
          if (mout->get("every_time")) {
            mout->erase("every_time");
            const double melt_collisions =
                spec.melt.collisions_per_particle
                    ? *spec.melt.collisions_per_particle * static_cast<double>(N)
                    : 1e6;
            mout->insert_or_assign(
                "every_collisions",
                std::max<std::int64_t>(1, static_cast<std::int64_t>(melt_collisions / 100)));
          }
          try {
            m.config = io::config_from_table(mroot, spec.base.string(), base_dir);
          } catch (const io::ConfigError& e) {
            std::string msg = e.what();
            if (msg.rfind("config: ", 0) == 0) msg = msg.substr(8);
            throw SweepError("sweep: melt " + mid + " (" + p.origin + "): " + msg);
          }
          // Its final snapshot is snapshots/snapshot_<collisions, 12 digits>.xyz: the melt
          // stages must be given in collisions, so that the count is known now.
          std::uint64_t mc = 0;
          for (const auto& st : m.config.stages) {
            if (!st.collisions)
              fail("[melt] reuse = true: the melt stage '" + st.name +
                   "' must be given in collisions (not time), so that the name of its final "
                   "snapshot is known before it runs");
            mc += *st.collisions;
          }
          m.est_collisions = static_cast<double>(mc);
          char name[64];
          std::snprintf(name, sizeof name, "snapshot_%012llu.xyz",
                        static_cast<unsigned long long>(mc));
          m.final_snapshot = (sweep_dir / "melts" / mid / "snapshots" / name).string();
          it = melt_index.emplace(mid, plan.melts.size()).first;
          plan.melts.push_back(std::move(m));
        }
        const Melt& m = plan.melts[it->second];
        run.melt = mid;
        // The production: the stages from sweep.stage on, starting from the melt's final state.
        toml::array stages;
        const toml::array* all = root["stage"].as_array();
        for (std::size_t k = plan.stage_index; k < all->size(); ++k) stages.push_back(*all->get(k));
        root.insert_or_assign("stage", std::move(stages));
        sys->insert_or_assign("init_file", m.final_snapshot);
        sys->insert_or_assign("N", N);
        sys->insert_or_assign("density", density);
        sys->erase("box");
      }
      try {
        run.config = io::config_from_table(root, spec.base.string(), base_dir);
      } catch (const io::ConfigError& e) {
        std::string msg = e.what();
        if (msg.rfind("config: ", 0) == 0) msg = msg.substr(8);
        throw SweepError("sweep: run " + run.id + " (" + p.origin + "): " + msg);
      }
      plan.runs.push_back(std::move(run));
    }
  }
  return plan;
}

// ------------------------------------------------------------------------------------------------
// Files of the sweep directory.

// Shortest round-trip decimal; whole numbers below 2^53 as integers (2e5 -> 200000); empty for
// NaN and infinities.
std::string csv_number(double x) {
  if (!std::isfinite(x)) return std::string();
  if (x == std::floor(x) && std::fabs(x) < 9.0e15)
    return std::to_string(static_cast<std::int64_t>(x));
  return io::format_shortest(x);
}

const std::vector<std::string> kRunColumns = {"id",
                                              "N",
                                              "density",
                                              "alpha",
                                              "replica",
                                              "seed",
                                              "cores",
                                              "mem_mb",
                                              "runtime_min",
                                              "time",
                                              "config",
                                              "dir",
                                              "melt",
                                              "growth_rate",
                                              "growth_time",
                                              "liftup_time",
                                              "production_time",
                                              "every_time",
                                              "theory_N_c",
                                              "est_collisions"};

// A table of text cells through io::CsvWriter (quoted where needed), written to a temporary file
// and renamed over `path`, so readers (the Snakefile) never see half of it.
void write_table(const fs::path& path, const std::vector<std::string>& columns,
                 const std::vector<std::vector<std::string>>& rows) {
  const fs::path tmp = path.string() + ".tmp";
  {
    io::CsvWriter w(tmp, columns);
    std::vector<io::CsvCell> cells;
    for (const auto& row : rows) {
      cells.assign(row.begin(), row.end());
      w.write_row(cells);
    }
    w.sync();
  }
  fs::rename(tmp, path);
}

void write_runs_csv(const Plan& plan, const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  for (const Run& r : plan.runs) {
    rows.push_back({r.id,
                    std::to_string(r.N),
                    io::format_shortest(r.density),
                    io::format_shortest(r.alpha),
                    std::to_string(r.replica),
                    std::to_string(r.seed),
                    std::to_string(r.resources.cores),
                    std::to_string(r.resources.mem_mb),
                    std::to_string(r.resources.runtime_min),
                    slurm_time(r.resources.runtime_min),
                    "configs/" + r.id + ".toml",
                    "runs/" + r.id,
                    r.melt,
                    csv_number(r.growth_rate),
                    csv_number(r.growth_time),
                    csv_number(r.liftup_time),
                    csv_number(r.production_time),
                    csv_number(r.every_time),
                    csv_number(r.N_c),
                    csv_number(std::round(r.est_collisions))});
  }
  write_table(path, kRunColumns, rows);
}

const std::vector<std::string> kMeltColumns = {"id",   "N",      "density", "replica",
                                               "seed", "cores",  "mem_mb",  "runtime_min",
                                               "time", "config", "dir",     "est_collisions"};

void write_melts_csv(const Plan& plan, const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  for (const Melt& m : plan.melts) {
    rows.push_back({m.id, std::to_string(m.N), io::format_shortest(m.density),
                    std::to_string(m.replica), std::to_string(m.seed),
                    std::to_string(m.resources.cores), std::to_string(m.resources.mem_mb),
                    std::to_string(m.resources.runtime_min), slurm_time(m.resources.runtime_min),
                    "configs/melt_" + m.id + ".toml", "melts/" + m.id,
                    csv_number(std::round(m.est_collisions))});
  }
  write_table(path, kMeltColumns, rows);
}

// The first line (outside [meta]) where two effective configurations differ.
std::string first_difference(const io::RunConfig& a, const io::RunConfig& b) {
  auto body = [](const io::RunConfig& c) {
    std::vector<std::string> lines;
    std::istringstream in(io::to_toml(c));
    bool meta = false;
    std::string section;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      if (line[0] == '[') {
        meta = line == "[meta]";
        section = line;
        continue;
      }
      if (!meta) lines.push_back(section + " " + line);
    }
    return lines;
  };
  const auto la = body(a), lb = body(b);
  for (std::size_t k = 0; k < std::max(la.size(), lb.size()); ++k) {
    const std::string x = k < la.size() ? la[k] : "(nothing)";
    const std::string y = k < lb.size() ? lb[k] : "(nothing)";
    if (x != y) return "'" + x + "' there, '" + y + "' now";
  }
  return "differences outside the printed keys";
}

std::string run_state(const fs::path& run_dir) {
  const fs::path status = run_dir / "status.json";
  if (!fs::exists(status))
    return fs::exists(run_dir / "checkpoint.bin") ? "interrupted" : "not started";
  try {
    return io::read_json(status).value("state", "unknown");
  } catch (...) {
    return "unknown";
  }
}

struct WriteCounts {
  int finished = 0, resumable = 0, fresh = 0;
};

WriteCounts write_sweep_directory(const Plan& plan, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "configs", ec);
  if (!ec) fs::create_directories(dir / "runs", ec);
  if (!ec) fs::create_directories(dir / "logs" / "slurm", ec);
  if (ec)
    throw SweepError("sweep: cannot create the sweep directory '" + dir.string() +
                     "': " + ec.message());
  WriteCounts counts;
  // Check every existing run and melt before writing anything: a run directory started with
  // another configuration is never silently reused.
  struct Entry {
    std::string id;
    const io::RunConfig* config;
    fs::path dir;
  };
  std::vector<Entry> entries;
  for (const Melt& m : plan.melts)
    entries.push_back({"melt " + m.id, &m.config, dir / "melts" / m.id});
  for (const Run& r : plan.runs) entries.push_back({"run " + r.id, &r.config, dir / "runs" / r.id});
  for (const Entry& e : entries) {
    const fs::path& run_dir = e.dir;
    if (fs::exists(run_dir / "config.toml")) {
      io::RunConfig old;
      try {
        old = io::load_config(run_dir / "config.toml");
      } catch (const std::exception& ex) {
        throw SweepError("sweep: " + e.id + ": cannot read its configuration " +
                         (run_dir / "config.toml").string() + ": " + ex.what());
      }
      if (!(old == *e.config)) {
        throw SweepError("sweep: " + e.id + " in " + run_dir.string() +
                         " was started with another configuration than the sweep now gives (" +
                         first_difference(old, *e.config) +
                         "); use another --out, or remove that run directory to start it again");
      }
    }
  }
  for (const Run& r : plan.runs) {
    const fs::path run_dir = dir / "runs" / r.id;
    const std::string st = run_state(run_dir);
    if (st == "finished")
      ++counts.finished;
    else if (fs::exists(run_dir / "checkpoint.bin"))
      ++counts.resumable;
    else
      ++counts.fresh;
  }
  for (const Melt& m : plan.melts) {
    const fs::path cfg = dir / "configs" / ("melt_" + m.id + ".toml");
    bool write = true;
    if (fs::exists(cfg)) {
      try {
        write = !(io::load_config(cfg) == m.config);
      } catch (...) {
        write = true;
      }
    }
    if (write) {
      io::write_file_atomic(cfg,
                            io::to_toml(m.config, {{"sweep_melt", m.id},
                                                   {"sweep_replica", std::to_string(m.replica)},
                                                   {"sweep_file", plan.spec.file.string()}}));
    }
  }
  if (!plan.melts.empty()) {
    fs::create_directories(dir / "melts", ec);
    write_melts_csv(plan, dir / "melts.csv");
  } else if (fs::exists(dir / "melts.csv")) {
    fs::remove(dir / "melts.csv", ec);
  }
  for (const Run& r : plan.runs) {
    const fs::path cfg = dir / "configs" / (r.id + ".toml");
    bool write = true;
    if (fs::exists(cfg)) {
      try {
        write = !(io::load_config(cfg) == r.config);
      } catch (...) {
        write = true;
      }
    }
    // Unchanged configurations are not rewritten (their mtimes stay as they are).
    if (write) {
      io::write_file_atomic(cfg,
                            io::to_toml(r.config, {{"sweep_run", r.id},
                                                   {"sweep_replica", std::to_string(r.replica)},
                                                   {"sweep_file", plan.spec.file.string()}}));
    }
  }
  write_runs_csv(plan, dir / "runs.csv");
  const fs::path copy = dir / "sweep.toml";
  if (!(fs::exists(copy) && fs::equivalent(copy, plan.spec.file, ec))) {
    io::write_file_atomic(copy, plan.spec.text);
  }
  json j;
  j["version"] = std::string(kVersion) + " (" + kGitDescribe + ")";
  j["sweep_file"] = plan.spec.file.string();
  j["base"] = plan.spec.base.string();
  j["stage"] = plan.stage_name;
  j["stage_index"] = plan.stage_index;
  j["base_seed"] = plan.base_seed;
  j["seed_rule"] = plan.spec.melt.reuse ? kMeltSeedRule : kSeedRule;
  j["melt_reuse"] = plan.spec.melt.reuse;
  j["melts"] = plan.melts.size();
  if (plan.spec.production.set) {
    const ProductionSpec& ps = plan.spec.production;
    j["production"] = {{"growth_times", ps.growth_times},
                       {"liftup_times", ps.liftup_times},
                       {"min_time", ps.min_time},
                       {"max_time", ps.max_time},
                       {"samples_per_time", ps.samples_per_time},
                       {"min_samples", ps.min_samples},
                       {"max_samples", ps.max_samples}};
  }
  double coll = 0;
  for (const Melt& m : plan.melts) coll += m.est_collisions;
  for (const Run& r : plan.runs) coll += std::isfinite(r.est_collisions) ? r.est_collisions : 0;
  j["est_collisions"] = coll;
  j["set"] = plan.spec.sets;
  j["runs"] = plan.runs.size();
  io::write_json_atomic(dir / "sweep.json", j);
  return counts;
}

// ------------------------------------------------------------------------------------------------
// Snakemake.

// Absolute, normalised, without a trailing separator ("DIR/." and "DIR/" give "DIR").
fs::path normal_directory(const fs::path& p) {
  fs::path d = fs::absolute(p).lexically_normal();
  if (d.filename().empty() && d.has_parent_path() && d != d.root_path()) d = d.parent_path();
  return d;
}

fs::path repo_root() {
  return fs::path(GRANSHEAR_PYTHON_DIR).parent_path();
}

std::optional<fs::path> find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string p = path;
  for (std::size_t pos = 0;;) {
    const std::size_t c = p.find(':', pos);
    const std::string dir = p.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
    const fs::path cand = fs::path(dir.empty() ? "." : dir) / name;
    if (access(cand.c_str(), X_OK) == 0 && fs::is_regular_file(cand)) return cand;
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return std::nullopt;
}

// Start argv in a process group of its own, so a stop signal reaches snakemake and the runs it
// started (but not whoever started us) through one killpg.
int run_in_own_group(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::fflush(stdout);
  std::fflush(stderr);
  ForwardingStopGuard guard;
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], nullptr, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    std::fprintf(stderr, "granshear sweep: cannot start %s: %s\n", argv[0].c_str(),
                 std::strerror(rc));
    return 1;
  }
  int forwarded = 0;
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, 0);
    if (w == pid) break;
    if (w < 0 && errno == EINTR) {
      const int sig = ForwardingStopGuard::signal_received();
      if (sig != 0 && forwarded == 0) {
        std::fprintf(stderr,
                     "\n[sweep] signal %d: stopping snakemake and the runs (they write "
                     "checkpoints) ...\n",
                     sig);
        killpg(pid, sig);
        forwarded = sig;
      }
      continue;
    }
    std::fprintf(stderr, "granshear sweep: waitpid: %s\n", std::strerror(errno));
    return 1;
  }
  if (forwarded) return 128 + forwarded;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

std::string resolve_profile(const std::string& profile) {
  std::error_code ec;
  if (fs::is_directory(profile, ec)) return fs::absolute(profile).lexically_normal().string();
  const fs::path shipped = repo_root() / "workflow" / "profiles" / profile;
  if (fs::is_directory(shipped / "", ec)) return shipped.string();
  return profile;  // snakemake looks in ~/.config/snakemake and /etc/xdg/snakemake
}

struct SweepArgs {
  std::string sweep_file;
  std::string out;
  std::string aggregate;
  std::string report;
  int cores = 0;
  std::string profile;
  bool dry_run = false;
  bool unlock = false;
};

std::vector<std::string> snakemake_command(const SweepArgs& a, const fs::path& snakemake,
                                           const fs::path& dir) {
  const fs::path snakefile = repo_root() / "workflow" / "Snakefile";
  std::vector<std::string> argv = {snakemake.string(), "--snakefile", snakefile.string(),
                                   "--directory", dir.string()};
  if (a.unlock) {
    argv.push_back("--unlock");
    return argv;
  }
  if (!a.profile.empty()) {
    argv.insert(argv.end(), {"--profile", resolve_profile(a.profile)});
  }
  if (a.cores > 0) {
    argv.insert(argv.end(), {"--cores", std::to_string(a.cores)});
  } else if (a.profile.empty()) {
    argv.insert(argv.end(),
                {"--cores", std::to_string(std::max(1u, std::thread::hardware_concurrency()))});
  }
  if (a.dry_run) argv.push_back("--dry-run");
  // Finished runs are never redone: a job is due only when its runs/<id>/done marker is missing
  // (no rule inputs, and only modification times and input sets trigger reruns, not a changed
  // executable path or Snakefile). Runs are independent: one failure does not stop the others.
  argv.insert(argv.end(), {"--keep-going", "--rerun-incomplete", "--rerun-triggers", "mtime",
                           "input", "--config", "granshear=" + self_executable().string()});
  return argv;
}

std::string quoted_command(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) {
    const bool plain =
        a.find_first_not_of(
            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./=:+,@%") ==
        std::string::npos;
    if (!s.empty()) s += ' ';
    if (plain && !a.empty()) {
      s += a;
    } else {
      s += '\'';
      for (char c : a) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
      s += '\'';
    }
  }
  return s;
}

int sweep_command(const SweepArgs& a) {
  const fs::path snakefile = repo_root() / "workflow" / "Snakefile";
  if (!fs::is_regular_file(snakefile)) {
    std::fprintf(stderr,
                 "granshear sweep: the workflow %s is missing (granshear was built from %s)\n",
                 snakefile.c_str(), repo_root().c_str());
    return 1;
  }
  const SweepSpec spec = read_sweep_file(a.sweep_file);
  const fs::path dir =
      normal_directory(a.out.empty() ? fs::path(a.sweep_file).stem() : fs::path(a.out));
  const Plan plan = make_plan(spec, dir);
  const auto snakemake = find_in_path("snakemake");
  if (!snakemake) {
    std::fprintf(stderr,
                 "granshear sweep: snakemake is not on PATH (Debian: apt install snakemake)\n");
    return 1;
  }
  if (a.unlock) return run_in_own_group(snakemake_command(a, *snakemake, dir));
  const WriteCounts c = write_sweep_directory(plan, dir);
  std::fprintf(stderr,
               "[sweep] %zu runs (%d finished, %d to resume from checkpoints, %d to start) in %s; "
               "alpha varies stage '%s'\n",
               plan.runs.size(), c.finished, c.resumable, c.fresh, dir.c_str(),
               plan.stage_name.c_str());
  {
    double melt_c = 0, run_c = 0;
    for (const Melt& m : plan.melts) melt_c += m.est_collisions;
    for (const Run& r : plan.runs) run_c += std::isfinite(r.est_collisions) ? r.est_collisions : 0;
    if (plan.spec.production.set || !plan.melts.empty()) {
      std::fprintf(stderr,
                   "[sweep] estimated collisions: %.3g in %zu melts + %.3g in productions (at the "
                   "melt's T; unstable runs heat up and cost more), about %.2f core-hours at 5e5 "
                   "collisions per CPU second\n",
                   melt_c, plan.melts.size(), run_c, (melt_c + run_c) / 5e5 / 3600);
    }
  }
  const std::vector<std::string> argv = snakemake_command(a, *snakemake, dir);
  std::fprintf(stderr, "[sweep] %s\n", quoted_command(argv).c_str());
  const int rc = run_in_own_group(argv);
  if (rc >= 128) {
    std::fprintf(
        stderr,
        "[sweep] stopped; runs in progress wrote checkpoints. Run the same command again "
        "to continue (if snakemake then reports a locked directory: add --unlock once).\n");
    return rc;
  }
  if (rc != 0) {
    std::fprintf(stderr,
                 "[sweep] snakemake failed (exit %d); see %s/logs/<id>.log of the failed runs. "
                 "Running the same command again resumes the unfinished runs.\n",
                 rc, dir.c_str());
    return 1;
  }
  if (!a.dry_run)
    std::fprintf(stderr,
                 "[sweep] done: %s/sweep.csv, ensemble.csv, stability_diagram.png, rheology.png\n",
                 dir.c_str());
  return 0;
}

// ------------------------------------------------------------------------------------------------
// The aggregate.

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

// Navier-Stokes (Enskog) rheology of the energy-balance state at T = 1: T/a^2 = 1 / a^2,
// a* = a / nu0 with nu0 = (16/5) n sqrt(pi T) (observables/pressure.hpp), eta* = eta / eta0.
void rheology_theory(double density, double alpha, Theory& t) {
  try {
    const double a = theory::energy_balance_shear_rate(density, 1.0, alpha);
    if (a > 0) {
      t.T_over_a2 = 1.0 / (a * a);
      t.a_star = a / ((16.0 / 5.0) * density * std::sqrt(std::numbers::pi));
    }
    t.eta_star = theory::reduced_coefficients(density, alpha).eta_star;
  } catch (const std::exception&) {
  }
}

// The above plus the linear stability of a cube of N particles.
Theory theory_at(double density, double alpha, double N) {
  Theory t;
  rheology_theory(density, alpha, t);
  try {
    const theory::StabilitySummary s = theory::stability_summary(density, alpha, N);
    t.N_c = s.N_c;
    t.alpha_c = s.alpha_c;
    t.growth_rate_T1 = s.growth_rate;
  } catch (const std::exception&) {
  }
  return t;
}

// Largest real part of the longitudinal (n, T, u_z) block at k: the heat-mode branch that goes
// unstable, at the run's own state (measured temperature, imposed shear rate; the base state is
// then not exactly steady, docs/theory.md).
double heat_mode_rate(double density, double T, double alpha, double shear_rate, double k) {
  try {
    const theory::LinearizedHydrodynamics op(density, T, alpha, shear_rate);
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

// `granshear sweep --aggregate DIR`: every finished run analysed with the reproduction's own rule
// (analysis::analyse_run), with its evidence and the theory at its point, into DIR/analysis.json;
// then python/granshear/sweep_aggregate.py writes the tables, the boundary brackets, report.md and
// the plots from it (docs/sweeps.md).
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
  json runs = json::array();
  std::vector<std::string> unfinished;
  std::set<double> densities, alphas;
  for (const auto& row : table.rows) {
    json r;
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const std::string& col = table.columns[c];
      if (col == "id" || col == "dir" || col == "melt" || col == "config" || col == "time") {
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
    const Theory th = theory_at(density, alpha, N);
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
      a["heat_mode_rate_own_state"] = finite(
          heat_mode_rate(density, T_fit, alpha, ra.shear_rate, 2.0 * std::numbers::pi / ra.box));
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
      curve = theory::critical_curve_vs_alpha(density, 241, alpha_lo);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[aggregate] no theory curve at density %g: %s\n", density, e.what());
    }
    for (const auto& p : curve) {
      Theory t;
      rheology_theory(density, p.alpha, t);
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
    for (int i = 0; i <= 120; ++i) {
      const double n = 0.01 + 0.49 * i / 120.0;
      double N_c = NAN, k_c = NAN;
      try {
        const theory::StabilitySummary s = theory::stability_summary(n, alpha, 1000.0);
        N_c = s.N_c;
        k_c = s.k_c;
      } catch (const std::exception&) {
      }
      density_lines.push_back(
          {{"alpha", alpha}, {"density", n}, {"k_c", finite(k_c)}, {"N_c", finite(N_c)}});
    }
  }

  json out;
  out["version"] = std::string(kVersion) + " (" + kGitDescribe + ")";
  out["sweep_dir"] = dir.string();
  out["runs_total"] = runs.size();
  out["finished"] = runs.size() - unfinished.size();
  out["unfinished"] = unfinished;
  out["verdict_rule"] = std::string(observables::stability_rule_text());
  out["theory_note"] =
      "Enskog / Navier-Stokes (docs/theory.md): N_c = n (2 pi / k_c)^3; T/a^2 = 1 / a(T=1)^2 at "
      "the energy-balance shear rate; eta* = eta / eta0; a* = a / nu0; growth_rate_T1 = the "
      "largest Re lambda at k = 2 pi / L at T = 1";
  try {
    out["plan"] = io::read_json(dir / "sweep.json");
  } catch (const std::exception&) {
    out["plan"] = nullptr;
  }
  out["runs"] = runs;
  out["melts"] = melts;
  out["theory_curves"] = curves;
  out["theory_density_lines"] = density_lines;
  io::write_json_atomic(dir / "analysis.json", out);

  if (!unfinished.empty()) {
    std::fprintf(stderr,
                 "[aggregate] %zu of %zu runs are not finished and are left out of the verdicts "
                 "and the plots: %s\n",
                 unfinished.size(), runs.size(), join(unfinished).c_str());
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

int dispatch(const SweepArgs& a) {
  try {
    if (!a.aggregate.empty()) return aggregate_command(a.aggregate, a.report);
    if (a.sweep_file.empty()) {
      std::fprintf(stderr, "granshear sweep: give a SWEEP.toml, or --aggregate DIR\n");
      return kUsageExit;
    }
    return sweep_command(a);
  } catch (const SweepError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kUsageExit;
  } catch (const io::Error& e) {
    std::fprintf(stderr, "granshear sweep: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granshear sweep: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

void register_sweep_command(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Many runs over alpha, N, density and seeds through Snakemake (locally or on Slurm), and "
      "their aggregate: stability diagram and rheology against the theory (docs/cluster.md)");
  auto* file =
      cmd->add_option("sweep_file", args->sweep_file, "Sweep file (TOML); see docs/cluster.md");
  cmd->add_option("--out", args->out, "Sweep directory (default: the sweep file's name)");
  cmd->add_option("--cores", args->cores,
                  "Cores for local execution (default: all; with --profile: the profile's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--profile", args->profile,
                  "Snakemake profile: 'local', 'slurm' (shipped in workflow/profiles), or a "
                  "directory / installed profile name");
  cmd->add_flag(
      "--dry-run", args->dry_run,
      "Write the run table and configurations, show what snakemake would run, run nothing");
  cmd->add_flag("--unlock", args->unlock,
                "Remove a stale snakemake lock on the sweep directory (after a crash) and exit");
  auto* agg = cmd->add_option("--aggregate", args->aggregate,
                              "Aggregate the sweep in DIR: sweep.csv, ensemble.csv, plots");
  agg->excludes(file);
  cmd->add_option("--report", args->report,
                  "With --aggregate: also copy report.md, the map plots and the CSV/JSON "
                  "tables into this directory (e.g. docs/stability)")
      ->needs(agg);
  cmd->callback([args]() {
    const int rc = dispatch(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace granshear::apps
