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

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "commands.hpp"
#include "io/config.hpp"
#include "sweep_aggregate.hpp"
#include "sweep_directory.hpp"
#include "sweep_plan.hpp"
#include "sweep_snakemake.hpp"
#include "sweep_spec.hpp"
#include "sweep_values.hpp"

namespace granshear::apps {

namespace {

namespace fs = std::filesystem;
using sweep::kUsageExit;
using sweep::Melt;
using sweep::Plan;
using sweep::Run;
using sweep::SweepArgs;

// The newest snakemake log of a sweep directory, or "" if there is none.
std::string newest_snakemake_log(const fs::path& dir) {
  std::error_code ec;
  fs::path best;
  fs::file_time_type best_time{};
  for (const auto& e : fs::directory_iterator(dir / ".snakemake" / "log", ec)) {
    if (e.path().extension() != ".log") continue;
    const auto t = e.last_write_time(ec);
    if (!ec && (best.empty() || t > best_time)) best = e.path(), best_time = t;
  }
  return best.string();
}

// After a failed snakemake: which runs did not finish and where to look. A run whose job never
// started (a refused submission, a failed melt before it) has no log: the hint names only files
// that exist.
void explain_failure(const Plan& plan, const fs::path& dir) {
  struct Item {
    std::string id, run_dir, log;
  };
  std::vector<Item> items;
  for (const Melt& m : plan.melts) items.push_back({m.id, "melts/" + m.id, "logs/melt_" + m.id});
  for (const Run& r : plan.runs) items.push_back({r.id, "runs/" + r.id, "logs/" + r.id});
  const std::string snakemake_log = newest_snakemake_log(dir);
  const std::string snakemake_hint =
      snakemake_log.empty() ? std::string("snakemake's messages above")
                            : "snakemake's messages above (also in " + snakemake_log + ")";
  std::size_t unfinished = 0, shown = 0;
  for (const Item& it : items) {
    if (fs::exists(dir / it.run_dir / "done")) continue;
    if (++unfinished > 10) continue;
    ++shown;
    const std::string state = sweep::run_state(dir / it.run_dir);
    std::string where;
    if (fs::exists(dir / (it.log + ".log"))) where = it.log + ".log";
    std::error_code ec;
    std::string slurm_out;  // the Slurm output of its last job (the largest job id)
    for (const auto& e : fs::directory_iterator(dir / "logs" / "slurm", ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(it.id + "-", 0) != 0 || e.path().extension() != ".out") continue;
      if (name.size() > slurm_out.size() || (name.size() == slurm_out.size() && name > slurm_out))
        slurm_out = name;
    }
    if (!slurm_out.empty()) where += (where.empty() ? "" : " and ") + ("logs/slurm/" + slurm_out);
    std::fprintf(stderr, "[sweep]   %s (%s): %s\n", it.id.c_str(), state.c_str(),
                 where.empty() ? ("never started, so it has no log: see " + snakemake_hint).c_str()
                               : ("see " + where).c_str());
  }
  if (unfinished == 0) {
    const bool agg = fs::exists(dir / "logs" / "aggregate.log");
    std::fprintf(stderr, "[sweep] every run finished; the aggregate failed: see %s\n",
                 agg ? (dir / "logs" / "aggregate.log").c_str() : snakemake_hint.c_str());
  } else if (unfinished > shown) {
    std::fprintf(stderr, "[sweep]   ... and %zu more\n", unfinished - shown);
  }
}

int sweep_command(const SweepArgs& a) {
  const fs::path snakefile = sweep::repo_root() / "workflow" / "Snakefile";
  if (!fs::is_regular_file(snakefile)) {
    std::fprintf(stderr,
                 "granshear sweep: the workflow %s is missing (granshear was built from %s)\n",
                 snakefile.c_str(), sweep::repo_root().c_str());
    return 1;
  }
  const sweep::SweepSpec spec = sweep::read_sweep_file(a.sweep_file);
  const fs::path dir =
      sweep::normal_directory(a.out.empty() ? fs::path(a.sweep_file).stem() : fs::path(a.out));
  const Plan plan = sweep::make_plan(spec, dir);
  const auto snakemake = sweep::find_in_path("snakemake");
  if (!snakemake) {
    std::fprintf(stderr,
                 "granshear sweep: snakemake is not on PATH (Debian: apt install snakemake)\n");
    return 1;
  }
  if (a.unlock) return run_forwarding_stop_signals(sweep::snakemake_command(a, *snakemake, dir));
  const sweep::WriteCounts c = sweep::write_sweep_directory(plan, dir);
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
      // Engine speeds (BENCHMARKS.md, docs/two-dimensions.md): ~5e5 collisions per CPU second
      // for spheres at N ~ 1e4, ~1e6 for disks (d = 2).
      const double speed = plan.dimension == 2 ? 1e6 : 5e5;
      const char* speed_text = plan.dimension == 2 ? "1e6" : "5e5";
      std::fprintf(stderr,
                   "[sweep] estimated collisions: %.3g in %zu melts + %.3g in productions (at the "
                   "melt's T; unstable runs heat up and cost more), about %.2f core-hours at %s "
                   "collisions per CPU second\n",
                   melt_c, plan.melts.size(), run_c, (melt_c + run_c) / speed / 3600, speed_text);
    }
  }
  const std::vector<std::string> argv = sweep::snakemake_command(a, *snakemake, dir);
  std::fprintf(stderr, "[sweep] %s\n", sweep::quoted_command(argv).c_str());
  const int rc = run_forwarding_stop_signals(argv);
  if (rc >= 128) {
    std::fprintf(stderr,
                 "[sweep] stopped; runs in progress wrote checkpoints. Run the same command again "
                 "to continue (if snakemake then reports a locked directory: make sure no job of "
                 "the sweep still runs, squeue -u $USER on a cluster, then add --unlock once).\n");
    return rc;
  }
  if (rc != 0) {
    std::fprintf(stderr, "[sweep] snakemake failed (exit %d); in %s:\n", rc, dir.c_str());
    explain_failure(plan, dir);
    std::fprintf(stderr, "[sweep] running the same command again resumes the unfinished runs.\n");
    return 1;
  }
  if (!a.dry_run)
    std::fprintf(stderr,
                 "[sweep] done: %s/sweep.csv, ensemble.csv, stability_diagram.png, rheology.png\n",
                 dir.c_str());
  return 0;
}

int dispatch(const SweepArgs& a) {
  try {
    if (!a.aggregate.empty()) return sweep::aggregate_command(a.aggregate, a.report);
    if (a.sweep_file.empty()) {
      std::fprintf(stderr, "granshear sweep: give a SWEEP.toml, or --aggregate DIR\n");
      return kUsageExit;
    }
    return sweep_command(a);
  } catch (const sweep::SweepError& e) {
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
