// granshear reproduce [--quick] [--out DIR] [--jobs N]: the study's experiments, figures and a
// report comparing them with the linear theory (docs/model.md section 3, issue 5).
//
// Pipeline: one elastic melt per system size (FCC at n = 0.25, 5e7 collisions), then the four
// productions from the melted states at the energy-balance shear rate, independent runs in
// parallel up to --jobs; each run is a `granshear run` in DIR/runs/<name>, so an interrupted
// reproduction continues from the runs' checkpoints when started again. Then the analysis of every
// production with one stability rule (reproduce.json), with per run a "modes" block (the mode
// analysis of `granshear modes`, docs/modes.md: which mode leaves its noise floor first, its rate,
// the theory's eigenvalue and transient gain), the theory outputs (DIR/theory), and the figures
// and report.md (python/granshear/reproduce_figures.py).
#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "analysis/mode_analysis.hpp"
#include "analysis/run_analysis.hpp"
#include "child_process.hpp"
#include "commands.hpp"
#include "granshear/version.hpp"
#include "io/config.hpp"
#include "io/json.hpp"
#include "observables/verdict.hpp"
#include "python_runner.hpp"
#include "simulation/progress.hpp"
#include "theory/stability.hpp"

namespace granshear::apps {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr double kDensity = 0.25;
constexpr std::uint64_t kSeed = 1;

struct Plan {
  bool quick = false;
  std::uint64_t melt = 50000000;              // the study's elastic melt
  std::uint64_t production = 100000000;       // N = 13500, see production_reason()
  std::uint64_t production_small = 10000000;  // N = 500, see production_reason()
  // Productions sample by simulation time (issue 9): the mode analysis needs equally spaced
  // samples that resolve the lift-up time 1 / (nu k^2) (4.8 at N = 500; 38-46 at N = 13500,
  // k = 2 pi / L) and, at N = 13500, the early growth (u_x leaves its noise floor at t ~ 3).
  double every_time = 0.25;             // N = 13500
  double every_time_small = 1.0;        // N = 500
  std::uint64_t every = 500000;         // the melts' sampling interval (collisions): melt / 100
  std::uint64_t snapshots = 25;         // snapshots per production
  std::uint64_t cycle_snapshots = 150;  // for the run whose temperature cycle is shown
};

Plan make_plan(bool quick, std::uint64_t production_override) {
  Plan p;
  p.quick = quick;
  if (quick) {
    p.melt = 500000;
    p.production = 3000000;
    p.production_small = 3000000;
    p.every_time = 0.5;
    p.every = p.melt / 100;
    p.snapshots = 8;
    p.cycle_snapshots = 16;
  }
  if (production_override > 0) {
    p.production = production_override;
    p.production_small = std::min(production_override, p.production_small);
  }
  return p;
}

std::string production_reason(const Plan& p) {
  std::ostringstream s;
  if (p.quick) {
    s << "Quick mode (smoke test of the pipeline): " << p.production
      << " production collisions per run (" << p.production / 13500.0
      << " per particle at N = 13500), far too short for temperature cycles; the verdicts and "
         "growth rates of a quick run are not results.";
    return s.str();
  }
  s << p.production << " collisions per production run at N = 13500 (" << p.production / 13500.0
    << " collisions per particle). Chosen from the runs: "
       "in an exploratory run of N = 13500, alpha = 0.7 (same protocol, 9e7 production "
       "collisions) the u_x(z) structure left its noise floor within the first 1e6 collisions of "
       "shear, T rose from 0.77 to about 2 within 5e6 collisions and then cycled with a median "
       "period of 5.8e6 collisions (14 cycles, growing in amplitude from T = 1.6-2.8 to "
       "1.5-7.6). 1e8 collisions therefore show more than ten cycles of the unstable runs, and "
       "the stable run at alpha = 0.9 is 7400 collisions per particle long, far beyond its "
       "relaxation. N = 500: "
    << p.production_small << " collisions (" << p.production_small / 500.0
    << " per particle, about 1.9e4 time units, some 4000 times its lift-up time 1/(nu k^2) = "
       "4.8): a stable run whose statistics need no more, and its time sampling (every "
    << p.every_time_small
    << " time units) would make 1e8 collisions 1.9e5 samples (3 GB of output). Samples are "
       "taken every "
    << p.every_time << " time units at N = 13500 (" << p.every_time_small
    << " at N = 500), so the early growth and the lift-up time are resolved "
       "(docs/reproduction.md). "
       "The length keeps the full reproduction within about 30 minutes on two cores at the "
       "engine's speed.";
  return s.str();
}

struct Job {
  std::string name;
  fs::path dir;
  fs::path config;
  std::vector<std::string> deps;
  pid_t pid = -1;
  enum State { kWaiting, kRunning, kDone, kFailed, kSkipped } state = kWaiting;
  std::chrono::steady_clock::time_point started;
  std::uint64_t total = 0;  // collisions of the run (its config), for the progress and ETA
  fs::path log() const { return dir.string() + ".log"; }
  // Progress read from the run's timeseries.csv (the child's own progress line needs a terminal).
  bool seen = false;
  double first_collisions = 0, collisions = 0, temperature = NAN;
  std::chrono::steady_clock::time_point first_seen;
};

// The last complete row of DIR/timeseries.csv: collisions and T. False if there is none yet.
bool read_last_sample(const fs::path& dir, double& collisions, double& temperature) {
  std::ifstream f(dir / "timeseries.csv", std::ios::binary);
  if (!f) return false;
  std::string header;
  if (!std::getline(f, header)) return false;
  auto column = [&](const std::string& name) {
    std::size_t k = 0, start = 0;
    for (;;) {
      const std::size_t end = header.find(',', start);
      if (header.substr(start, end == std::string::npos ? std::string::npos : end - start) == name)
        return static_cast<long>(k);
      if (end == std::string::npos) return -1L;
      start = end + 1;
      ++k;
    }
  };
  const long ic = column("collisions"), it = column("T");
  if (ic < 0 || it < 0) return false;
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  const std::streamoff from =
      std::max<std::streamoff>(static_cast<std::streamoff>(header.size()) + 1, size - 65536);
  if (size <= from) return false;
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  f.seekg(from);
  f.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  tail.resize(static_cast<std::size_t>(f.gcount()));
  // The last complete row ends at the last newline (a row being written has none yet).
  const std::size_t last_nl = tail.rfind('\n');
  if (last_nl == std::string::npos) return false;
  const std::size_t prev_nl = last_nl == 0 ? std::string::npos : tail.rfind('\n', last_nl - 1);
  std::size_t begin = 0;
  if (prev_nl != std::string::npos) {
    begin = prev_nl + 1;
  } else if (from > static_cast<std::streamoff>(header.size()) + 1) {
    return false;  // a row longer than the tail read
  }
  const std::string row = tail.substr(begin, last_nl - begin);
  std::vector<std::string> fields;
  std::stringstream ss(row);
  for (std::string x; std::getline(ss, x, ',');) fields.push_back(x);
  if (static_cast<long>(fields.size()) <= std::max(ic, it)) return false;
  try {
    collisions = std::stod(fields[static_cast<std::size_t>(ic)]);
    temperature = std::stod(fields[static_cast<std::size_t>(it)]);
  } catch (...) {
    return false;
  }
  return true;
}

// Update j's progress from its timeseries; returns the compact text ("" if nothing yet).
std::string job_progress(Job& j, bool compact) {
  double c = 0, T = NAN;
  const auto now = std::chrono::steady_clock::now();
  if (read_last_sample(j.dir, c, T)) {
    if (!j.seen) {
      j.seen = true;
      j.first_collisions = c;
      j.first_seen = now;
    }
    j.collisions = c;
    j.temperature = T;
  }
  if (!j.seen) {
    return compact ? j.name + " starting" : fmt::format("{:<18} starting (no sample yet)", j.name);
  }
  const double wall = std::chrono::duration<double>(now - j.first_seen).count();
  const double rate = wall > 0.5 ? (j.collisions - j.first_collisions) / wall : NAN;
  const double frac =
      j.total > 0 ? std::min(1.0, j.collisions / static_cast<double>(j.total)) : NAN;
  const double eta = rate > 0 ? (static_cast<double>(j.total) - j.collisions) / rate : NAN;
  const std::string rate_text = std::isfinite(rate) ? fmt::format("{:.3g}", rate) : "?";
  if (compact) {
    return fmt::format("{} {:.0f}% {}/s ETA {} T={:.3g}", j.name, 100 * frac, rate_text,
                       simulation::format_duration(eta), j.temperature);
  }
  return fmt::format("{:<18} {:>5.1f}%  {:.4g} of {:.4g} collisions  {} coll/s  ETA {}  T = {:.4g}",
                     j.name, 100 * frac, j.collisions, static_cast<double>(j.total), rate_text,
                     simulation::format_duration(eta), j.temperature);
}

void append_to_log(const Job& j, const std::string& line) {
  std::ofstream f(j.log(), std::ios::app);
  f << line << '\n';
}

// The last `n` lines of a log, for a failed run's message.
std::string log_tail(const fs::path& log, std::size_t n) {
  std::ifstream f(log);
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) {
    if (l.empty()) continue;
    lines.push_back(l);
    if (lines.size() > n) lines.erase(lines.begin());
  }
  std::string out;
  for (const auto& l : lines) out += "    | " + l + "\n";
  return out;
}

std::string melt_name(int n) {
  return "melt_N" + std::to_string(n);
}
std::string run_name(int n, double alpha) {
  return fmt::format("N{}_alpha{:.1f}", n, alpha);
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

std::string melt_config(int n, const Plan& p) {
  using io::toml_line;
  auto cnt = [](std::uint64_t c) { return static_cast<std::int64_t>(c); };
  return "# Elastic melt of the FCC start (docs/model.md section 3, step 2), written by granshear "
         "reproduce\n[system]\n" +
         toml_line("N", std::int64_t{n}) + toml_line("density", kDensity) +
         toml_line("lattice", std::string("fcc")) + toml_line("seed", cnt(kSeed)) +
         toml_line("temperature", 1.0) + "\n[[stage]]\n" + toml_line("name", std::string("melt")) +
         toml_line("alpha", 1.0) + toml_line("shear_rate", 0.0) +
         toml_line("collisions", cnt(p.melt)) + "\n[output]\n" +
         toml_line("every_collisions", cnt(p.every)) +
         toml_line("snapshot_every_collisions", std::int64_t{0}) +
         toml_line("checkpoint_every_collisions", cnt(p.melt / 4)) + toml_line("h5md", false);
}

fs::path melt_final_snapshot(const fs::path& melt_dir, const Plan& p) {
  return melt_dir / "snapshots" / fmt::format("snapshot_{:012}.xyz", p.melt);
}

std::string production_config(int n, double alpha, const fs::path& init, const Plan& p) {
  using io::toml_line;
  auto cnt = [](std::uint64_t c) { return static_cast<std::int64_t>(c); };
  // The run whose temperature cycle the figures show gets dense snapshots.
  const std::uint64_t snaps = (n == 13500 && alpha == 0.7) ? p.cycle_snapshots : p.snapshots;
  const bool small = n < 13500;
  const std::uint64_t length = small ? p.production_small : p.production;
  return "# Production at the energy-balance shear rate (docs/model.md section 3, step 3), "
         "written by granshear reproduce\n[system]\n" +
         toml_line("init_file", init.string()) + toml_line("seed", cnt(kSeed)) + "\n[[stage]]\n" +
         toml_line("name", std::string("production")) + toml_line("alpha", alpha) +
         toml_line("shear_rate", std::string("energy-balance")) +
         toml_line("collisions", cnt(length)) + "\n[output]\n" +
         toml_line("every_time", small ? p.every_time_small : p.every_time) +
         toml_line("snapshot_every_collisions", cnt(length / snaps)) +
         toml_line("trajectory_every_collisions", cnt(length / 10)) +
         toml_line("checkpoint_every_collisions", cnt(length / 20)) +
         toml_line("profile_bins", std::int64_t{32});
}

bool finished(const fs::path& dir) {
  const fs::path status = dir / "status.json";
  if (!fs::exists(status)) return false;
  try {
    return io::read_json(status).value("state", "") == "finished";
  } catch (...) {
    return false;
  }
}

// Run the jobs respecting dependencies, at most `jobs` at a time. Returns 0, or 128 + signal
// after forwarding it to the running children (which checkpoint), or 1 if a job failed.
//
// Each child is a `granshear run` whose stdout and stderr go to DIR/runs/<name>.log (its stage
// lines, warnings and errors; the parent adds a start line, a progress line every
// `progress_every` seconds and the exit status). The parent shows the progress of the running
// children, read from their timeseries.csv: on a terminal one line rewritten in place with every
// running run (percentage, rate, ETA, T); otherwise a plain line per running run every
// `progress_every` seconds.
int run_jobs(std::vector<Job>& list, int jobs, const fs::path& exe, double progress_every) {
  ForwardingStopGuard guard;
  std::map<pid_t, std::size_t> running;
  bool failed = false;
  const bool tty = isatty(STDERR_FILENO) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  bool line_shown = false;  // a progress line is on the terminal (cleared before other output)
  auto clear_line = [&] {
    if (line_shown) fmt::print(stderr, "\r\033[K");
    line_shown = false;
  };
  auto say = [&](const std::string& text) {
    clear_line();
    fmt::print(stderr, "{}", text);
    std::fflush(stderr);
  };
  auto last_tty = t0, last_plain = t0;
  for (;;) {
    for (std::size_t k = 0; k < list.size() && static_cast<int>(running.size()) < jobs; ++k) {
      Job& j = list[k];
      if (j.state != Job::kWaiting) continue;
      bool ready = true;
      for (const auto& d : j.deps) {
        for (const Job& o : list) {
          if (o.name == d && o.state != Job::kDone && o.state != Job::kSkipped) ready = false;
          if (o.name == d && o.state == Job::kFailed) j.state = Job::kFailed;
        }
      }
      if (j.state == Job::kFailed || !ready || failed) continue;
      if (finished(j.dir)) {
        say(fmt::format("[reproduce] {:<18} already finished, kept\n", j.name));
        j.state = Job::kSkipped;
        k = static_cast<std::size_t>(-1);  // dependents may be ready now
        continue;
      }
      std::vector<std::string> argv = {exe.string(), "run"};
      if (fs::exists(j.dir / "checkpoint.bin")) {
        argv.insert(argv.end(), {"--resume", j.dir.string()});
        say(fmt::format("[reproduce] {:<18} resuming from its checkpoint ({:.0f} s); log {}\n",
                        j.name, elapsed(), j.log().string()));
      } else {
        std::error_code ec;
        fs::remove_all(j.dir, ec);  // a run that never reached a checkpoint starts again
        argv.insert(argv.end(), {j.config.string(), "--out", j.dir.string()});
        say(fmt::format("[reproduce] {:<18} started ({:.0f} s); log {}\n", j.name, elapsed(),
                        j.log().string()));
      }
      fs::create_directories(j.dir.parent_path());
      {
        std::string cmd;
        for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
        append_to_log(j, "[reproduce] " + cmd);
      }
      j.pid = spawn_process(argv, j.log());
      j.state = Job::kRunning;
      j.started = std::chrono::steady_clock::now();
      j.seen = false;
      running[j.pid] = k;
    }
    if (running.empty()) break;
    const ChildExit e = wait_any_child_for(std::chrono::milliseconds(tty ? 500 : 1000));
    if (e.pid == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (tty && now - last_tty >= std::chrono::seconds(1)) {
        last_tty = now;
        std::string line;
        for (const auto& [pid, k] : running) {
          line += (line.empty() ? "" : " | ") + job_progress(list[k], true);
        }
        winsize ws{};
        const std::size_t width =
            ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 120;
        if (line.size() >= width) line.resize(width - 1);
        fmt::print(stderr, "\r\033[K{}", line);
        std::fflush(stderr);
        line_shown = true;
      }
      if (now - last_plain >= std::chrono::duration<double>(progress_every)) {
        last_plain = now;
        for (const auto& [pid, k] : running) {
          const std::string p = job_progress(list[k], false);
          append_to_log(list[k], "[reproduce] progress: " + p);
          if (!tty) say(fmt::format("[reproduce] {} ({:.0f} s)\n", p, elapsed()));
        }
      }
      continue;
    }
    if (e.pid < 0) {
      const int sig = ForwardingStopGuard::signal_received();
      for (const auto& [pid, k] : running) kill(pid, sig);
      for (std::size_t left = running.size(); left > 0; --left) {
        const ChildExit c = wait_any_child();
        const auto jt = running.find(c.pid);
        if (jt != running.end()) {
          append_to_log(list[jt->second], "[reproduce] stopped by signal " + std::to_string(sig) +
                                              "; exit status " + std::to_string(c.code));
        }
      }
      say(fmt::format(
          "[reproduce] stopped by signal {}; the runs wrote checkpoints; run the same command "
          "again to continue\n",
          sig));
      return 128 + sig;
    }
    const auto it = running.find(e.pid);
    if (it == running.end()) continue;
    Job& j = list[it->second];
    running.erase(it);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - j.started).count();
    // The last progress line goes to the log whatever the run's length (the periodic ones need
    // it to outlast --progress-every).
    append_to_log(j, "[reproduce] progress: " + job_progress(j, false));
    append_to_log(j, "[reproduce] exit status " + std::to_string(e.code));
    if (e.code == 0) {
      j.state = Job::kDone;
      say(fmt::format("[reproduce] {:<18} finished in {:.0f} s ({:.0f} s)\n", j.name, took,
                      elapsed()));
    } else {
      j.state = Job::kFailed;
      failed = true;
      say(fmt::format("[reproduce] {:<18} FAILED (exit {}); last lines of {}:\n{}", j.name, e.code,
                      j.log().string(), log_tail(j.log(), 6)));
    }
  }
  clear_line();
  return failed ? 1 : 0;
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical cores";
}

struct Args {
  bool quick = false;
  std::string out = "results/reproduction";
  int jobs = 0;
  std::uint64_t production = 0;
  double progress_every = 60;
};

int reproduce(const Args& a) {
  const Plan plan = make_plan(a.quick, a.production);
  const fs::path dir = fs::absolute(a.out);
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::error_code ec;
  fs::create_directories(dir / "configs", ec);
  if (ec) {
    fmt::print(stderr, "granshear reproduce: cannot create '{}': {}\n", dir.string(), ec.message());
    return 2;
  }
  // A directory made by a quick reproduction must not be mixed with a full one.
  const fs::path plan_file = dir / "plan.json";
  json plan_json = {{"quick", plan.quick},
                    {"melt_collisions", plan.melt},
                    {"production_collisions", plan.production},
                    {"production_collisions_N500", plan.production_small},
                    {"every_collisions", plan.every},
                    {"every_time", plan.every_time},
                    {"every_time_N500", plan.every_time_small},
                    {"snapshots", plan.snapshots},
                    {"cycle_snapshots", plan.cycle_snapshots},
                    {"density", kDensity},
                    {"seed", kSeed}};
  if (fs::exists(plan_file) && io::read_json(plan_file) != plan_json) {
    fmt::print(stderr,
               "granshear reproduce: '{}' holds a reproduction with another plan (quick or "
               "length differ, see plan.json); choose another --out or remove it\n",
               dir.string());
    return 2;
  }
  io::write_json_atomic(plan_file, plan_json);

  const fs::path exe = self_executable();
  std::vector<Job> list;
  const std::vector<std::pair<int, double>> runs = {
      {500, 0.7}, {13500, 0.7}, {13500, 0.9}, {13500, 0.6}};
  for (int n : {500, 13500}) {
    Job j;
    j.name = melt_name(n);
    j.dir = dir / "runs" / j.name;
    j.config = dir / "configs" / (j.name + ".toml");
    j.total = plan.melt;
    write_text(j.config, melt_config(n, plan));
    list.push_back(j);
  }
  for (const auto& [n, alpha] : runs) {
    Job j;
    j.name = run_name(n, alpha);
    j.dir = dir / "runs" / j.name;
    j.config = dir / "configs" / (j.name + ".toml");
    j.deps = {melt_name(n)};
    j.total = n < 13500 ? plan.production_small : plan.production;
    write_text(
        j.config,
        production_config(n, alpha, melt_final_snapshot(dir / "runs" / melt_name(n), plan), plan));
    list.push_back(j);
  }
  fmt::print(stderr, "[reproduce] {} reproduction in {} with {} parallel job(s)\n",
             plan.quick ? "quick" : "full", dir.string(), jobs);
  const int rc = run_jobs(list, jobs, exe, a.progress_every);
  if (rc >= 128) return rc;

  // Analysis: one rule for every run.
  json out;
  out["quick"] = plan.quick;
  out["version"] = std::string(kVersion) + " (" + kGitDescribe + ")";
  out["machine"] = machine_description();
  out["command"] = std::string("granshear reproduce") + (plan.quick ? " --quick" : "") + " --out " +
                   a.out + " --jobs " + std::to_string(jobs);
  out["density"] = kDensity;
  out["seed"] = kSeed;
  out["melt_collisions"] = plan.melt;
  out["production_collisions"] = plan.production;
  out["production_collisions_N500"] = plan.production_small;
  out["every_time"] = plan.every_time;
  out["every_time_N500"] = plan.every_time_small;
  out["production_reason"] = production_reason(plan);
  out["verdict_rule"] = std::string(observables::stability_rule_text());
  const theory::StabilitySummary th = theory::stability_summary(kDensity, 0.7, 13500);
  out["theory"] = {{"alpha", 0.7},
                   {"N", 13500},
                   {"density", kDensity},
                   {"k_c", th.k_c},
                   {"N_c", th.N_c},
                   {"alpha_c", th.alpha_c},
                   {"shear_rate", th.shear_rate},
                   {"growth_rate", th.growth_rate},
                   {"temperature", 1.0}};
  json jr = json::array();
  int analysed = 0;
  for (const auto& [n, alpha] : runs) {
    const std::string name = run_name(n, alpha);
    const fs::path rd = dir / "runs" / name;
    try {
      analysis::RunAnalysis ra = analysis::analyse_run(rd, name);
      json j = analysis::to_json(ra);
      j["dir"] = "runs/" + name;
      j["finished"] = finished(rd);
      // Mode by mode against the linear theory (issue 9, docs/modes.md): which mode leaves its
      // noise floor first, its rate, the theory's eigenvalue and transient gain. Never throws.
      j["modes"] = analysis::reproduce_modes_block(rd);
      if (j["modes"].contains("error")) {
        fmt::print(stderr, "[reproduce] mode analysis of {} failed: {}\n", name,
                   j["modes"]["error"].get<std::string>());
      }
      jr.push_back(j);
      ++analysed;
    } catch (const std::exception& e) {
      jr.push_back({{"name", name},
                    {"dir", "runs/" + name},
                    {"N", n},
                    {"alpha", alpha},
                    {"error", e.what()}});
      fmt::print(stderr, "[reproduce] cannot analyse {}: {}\n", name, e.what());
    }
  }
  out["runs"] = jr;
  io::write_json_atomic(dir / "reproduce.json", out);

  // Theory outputs for the headline case, then figures and the report.
  {
    const pid_t pid = spawn_process({exe.string(), "theory", "--density", "0.25", "--alpha", "0.7",
                                     "--particles", "13500", "--out", (dir / "theory").string()},
                                    dir / "theory.log");
    (void)pid;
    const ChildExit e = wait_any_child();
    if (e.code != 0) fmt::print(stderr, "[reproduce] theory outputs failed (see theory.log)\n");
  }
  const int py = run_python_module("granshear.reproduce_figures", {dir.string()});
  if (py != 0) {
    fmt::print(stderr, "[reproduce] figures/report failed (exit {})\n", py);
    return 1;
  }
  fmt::print(stderr, "[reproduce] done: {}/report.md\n", dir.string());
  for (const auto& r : jr) {
    if (r.contains("verdict")) {
      fmt::print(stderr, "  {:<16} T = {:.4g}  max|u_x|/sqrt(T) = {:.3g}  verdict: {}\n",
                 r["name"].get<std::string>(),
                 r["T_mean"].is_number() ? r["T_mean"].get<double>() : NAN,
                 r["max_mode_ux"].is_number() ? r["max_mode_ux"].get<double>() : NAN,
                 r["verdict"].get<std::string>());
    }
    if (r.contains("modes") && r["modes"].is_object() && r["modes"].contains("first_departure") &&
        r["modes"]["first_departure"].is_object()) {
      const json& fd = r["modes"]["first_departure"];
      const json& lam = fd["theory_eigenvalue"];
      fmt::print(stderr,
                 "  {:<16} first to depart: {} (m = {}) at t = {:.4g}, rate {}; theory {} "
                 "Re lambda = {:.3g}, lift-up gain {:.3g}\n",
                 "", fd["field"].get<std::string>(), fd["m"].get<int>(),
                 fd["departure_time"].is_number() ? fd["departure_time"].get<double>() : NAN,
                 fd["rate"].is_number() ? std::to_string(fd["rate"].get<double>()) : "not fitted",
                 fd["theory_branch"].get<std::string>(),
                 lam.is_object() && lam["re"].is_number() ? lam["re"].get<double>() : NAN,
                 fd["lift_up_gain"].is_number() ? fd["lift_up_gain"].get<double>() : NAN);
    }
  }
  return (rc == 0 && analysed == static_cast<int>(runs.size())) ? 0 : 1;
}

}  // namespace

void register_reproduce_command(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "Reproduce the study: runs, figures, and theory against simulation");
  cmd->add_flag("--quick", args->quick, "Scaled-down smoke version (minutes), same pipeline");
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Parallel runs (default: number of cores)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--production-collisions", args->production,
                  "Override the production length (collisions per run)")
      ->group("");
  cmd->add_option("--progress-every", args->progress_every,
                  "Seconds between progress lines in the logs (and on stderr when it is not a "
                  "terminal)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([args]() {
    const int rc = reproduce(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace granshear::apps
