#include "sweep_directory.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "granshear/version.hpp"
#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "io/number_format.hpp"
#include "sweep_resources.hpp"
#include "sweep_seeds.hpp"
#include "sweep_values.hpp"

namespace granshear::apps::sweep {

using json = nlohmann::ordered_json;

namespace {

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
                                              "est_collisions",
                                              "partition",
                                              "account"};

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
                    csv_number(std::round(r.est_collisions)),
                    r.resources.partition,
                    r.resources.account});
  }
  write_table(path, kRunColumns, rows);
}

const std::vector<std::string> kMeltColumns = {
    "id",          "N",    "density", "replica", "seed",           "cores",     "mem_mb",
    "runtime_min", "time", "config",  "dir",     "est_collisions", "partition", "account"};

void write_melts_csv(const Plan& plan, const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  for (const Melt& m : plan.melts) {
    rows.push_back(
        {m.id, std::to_string(m.N), io::format_shortest(m.density), std::to_string(m.replica),
         std::to_string(m.seed), std::to_string(m.resources.cores),
         std::to_string(m.resources.mem_mb), std::to_string(m.resources.runtime_min),
         slurm_time(m.resources.runtime_min), "configs/melt_" + m.id + ".toml", "melts/" + m.id,
         csv_number(std::round(m.est_collisions)), m.resources.partition, m.resources.account});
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

}  // namespace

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
  j["dimension"] = plan.dimension;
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

// Absolute, normalised, without a trailing separator ("DIR/." and "DIR/" give "DIR").
fs::path normal_directory(const fs::path& p) {
  fs::path d = fs::absolute(p).lexically_normal();
  if (d.filename().empty() && d.has_parent_path() && d != d.root_path()) d = d.parent_path();
  return d;
}
}  // namespace granshear::apps::sweep
