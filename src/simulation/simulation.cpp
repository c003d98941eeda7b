#include "simulation/simulation.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <variant>
#include <vector>

#include "engine/event_engine.hpp"
#include "engine/initial_state.hpp"
#include "granshear/version.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/csv.hpp"
#include "io/h5md.hpp"
#include "io/json.hpp"
#include "io/xyz.hpp"
#include "observables/temperature.hpp"
#include "rules/constant_alpha.hpp"
#include "rules/tc_model.hpp"
#include "simulation/collapse_detector.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "simulation/progress.hpp"
#include "simulation/sampler.hpp"
#include "simulation/state_check.hpp"
#include "simulation/stop_signal.hpp"
#include "simulation/summary.hpp"
#include "theory/uniform_shear.hpp"

namespace granshear::simulation {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint64_t kNone = ~0ull;
constexpr std::uint32_t kDriverFormat = 1;

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
         1e-6 * u.ru_stime.tv_usec;
}

// Smallest multiple of `every` strictly above c (kNone if every == 0).
std::uint64_t next_multiple(std::uint64_t c, std::uint64_t every) {
  return every == 0 ? kNone : (c / every + 1) * every;
}

// Everything of the driver that a checkpoint must carry (plain data).
struct DriverState {
  std::uint32_t format = kDriverFormat;
  std::int32_t stage = 0;        // current stage index
  std::int32_t stage_begun = 0;  // 1 once the stage's engine exists
  std::int32_t rule_kind = 0;    // 0 constant alpha, 1 TC model
  double alpha = 1, tc = 0, shear_rate = 0;
  std::uint64_t stage_start_collisions = 0;
  double stage_start_time = 0;
  double stage_start_temperature = 0;
  std::uint64_t events_before = 0;  // events of the engines of earlier stages
  std::uint64_t next_time_sample = 1;
  std::uint64_t last_sample_collisions = kNone;
  double last_sample_time = kNaN;
  std::int32_t last_sample_stage = -1;
  std::int32_t pad2 = 0;
  Accumulators window_start;
  std::uint64_t last_snapshot_collisions = kNone;
  std::uint64_t last_frame_collisions = kNone;
  std::uint64_t last_checkpoint_collisions = kNone;
  std::uint64_t timeseries_rows = 0, profile_rows = 0, snapshots = 0;
  double last_temperature = kNaN;
};

using AnyEngine = std::variant<EventEngine<ConstantAlpha>, EventEngine<TCModel>>;

// Dispatch once per call on the rule type; the event loop itself is a template instance.
template <class F>
decltype(auto) with_engine(std::optional<AnyEngine>& e, F&& f) {
  if (!e) throw std::logic_error("simulation: no engine");
  return std::visit([&](auto& eng) -> decltype(auto) { return f(eng); }, *e);
}

std::vector<std::string> profile_columns() {
  return {"collisions", "time",   "stage", "axis", "bin", "center", "count",
          "density",    "ux_lab", "ux",    "uy",   "uz",  "T"};
}

SystemState state_from_snapshot(const Snapshot& s) {
  SystemState st;
  st.L = s.L;
  st.shear_rate = s.shear_rate;
  st.strain = s.offset / s.L;
  st.time = s.time;
  st.collisions = s.collisions;
  st.r = s.r;
  st.v = s.v;
  st.image = s.image;
  return st;
}

}  // namespace

struct Simulation::Impl {
  io::RunConfig cfg;
  RunOptions opt;
  std::string config_toml;
  fs::path dir;
  SystemState initial;  // stage 0's starting state (fresh runs only)
  std::optional<AnyEngine> engine;
  EngineOptions engine_options;
  DriverState ds;
  std::optional<io::CsvWriter> timeseries, profiles;
  std::optional<io::H5mdWriter> h5;
  std::unique_ptr<Sampler> sampler;
  Progress progress{true};
  double stage_cpu_start = 0;
  Snapshot snap;  // scratch
  std::optional<CollapseDetector> collapse;  // watches the stage for inelastic collapse

  std::size_t particle_count = 0;
  double box = 0;

  // Finer control (Simulation::run_until and the methods after it): the limits of the current
  // call, and the start of the window of observe().
  Simulation::Limits limits;
  static constexpr int kPausedExit = -1, kStageEndExit = -2;
  int last_signal = 0;
  bool status_running = false;  // status.json says "running" (not rewritten by every call)
  Accumulators observe_start;
  std::int32_t observe_stage = -1;
  std::uint64_t observe_events_before = kNone;
  std::unique_ptr<Sampler> observe_sampler;

  // --- set-up ---------------------------------------------------------------------------------

  void set_engine_options() {
    if (cfg.engine.rebase_every_collisions) {
      engine_options.rebase_every_collisions = *cfg.engine.rebase_every_collisions;
    }
  }

  void make_sampler() {
    sampler = std::make_unique<Sampler>(particle_count, cfg.output.profile_bins,
                                        cfg.output.local_flow_bins, cfg.output.modes);
    progress = Progress(!opt.quiet);
  }

  void build_initial_state() {
    if (cfg.system.init_file) {
      const Snapshot s = io::read_xyz(*cfg.system.init_file);
      io::resolve_initial_state(cfg, s);
      initial = state_from_snapshot(s);
      initial.time = 0;
      initial.collisions = 0;
      check_initial_state(*cfg.system.init_file);
    } else {
      const std::int64_t N = *cfg.system.N;
      const double density =
          cfg.system.density ? *cfg.system.density : N / std::pow(*cfg.system.box, 3);
      initial = fcc_lattice(N, density);
      maxwell_velocities(initial, cfg.system.temperature, cfg.system.seed);
    }
    particle_count = initial.size();
    box = initial.L;
    // The cell grid needs at least 4 cells per side (sheared widths if any stage shears).
    bool sheared = initial.shear_rate != 0 || initial.strain != 0;
    for (const auto& st : cfg.stages) {
      sheared = sheared || st.shear_rate.energy_balance || st.shear_rate.value != 0;
    }
    ShearedCellGrid probe;
    try {
      probe.init(box, sheared, 1.0, 1);
    } catch (const std::invalid_argument& e) {
      throw io::ConfigError("system", std::string("config: system: ") + e.what());
    }
  }

  // A state from a file must be one the engine can run: two grains at least, none overlapping.
  void check_initial_state(const std::string& file) {
    if (initial.size() < 2) {
      throw io::ConfigError("system.init_file", "config: system.init_file '" + file + "' holds " +
                                                    std::to_string(initial.size()) +
                                                    " grain(s); a run needs at least 2");
    }
    if (const std::optional<Overlap> o = find_overlap(initial)) {
      char d[32];
      std::snprintf(d, sizeof d, "%.10g", o->distance);
      throw io::ConfigError(
          "system.init_file",
          "config: system.init_file '" + file + "': grains " + std::to_string(o->i) + " and " +
              std::to_string(o->j) + " overlap (centre distance " + d +
              " < sigma = 1, Lees-Edwards minimum image); hard spheres must not overlap: fix "
              "the state (or the box side Lattice= and LeesEdwardsOffset=) in that file");
    }
  }

  void prepare_directory() {
    std::error_code ec;
    if (fs::exists(dir / "checkpoint.bin") || fs::exists(dir / "config.toml")) {
      throw SetupError("output directory '" + dir.string() +
                       "' already holds a run; continue it with --resume " + dir.string() +
                       " or choose another --out");
    }
    fs::create_directories(dir / "snapshots", ec);
    if (ec) {
      throw SetupError("output directory '" + dir.string() +
                       "' cannot be created: " + ec.message());
    }
    const fs::path probe = dir / ".granshear-write-test";
    {
      std::ofstream f(probe);
      if (!f || !(f << "ok") || !f.flush()) {
        throw SetupError("output directory '" + dir.string() + "' is not writable");
      }
    }
    fs::remove(probe, ec);
  }

  void open_outputs_fresh() {
    io::write_file_atomic(dir / "config.toml", config_toml);
    timeseries.emplace(dir / "timeseries.csv", sampler->columns());
    profiles.emplace(dir / "profiles.csv", profile_columns());
    if (cfg.output.h5md) {
      io::H5mdMetadata meta;
      meta.author = "granshear";
      meta.config_toml = config_toml;
      meta.seed = cfg.system.seed;
      meta.parameters = {{"version", std::string(kVersion) + " (" + kGitDescribe + ")"}};
      h5.emplace(dir / "trajectory.h5", particle_count, meta);
    }
  }

  // --- the stage loop -------------------------------------------------------------------------

  const io::StageConfig& stage_cfg() const { return cfg.stages[ds.stage]; }

  template <class Rule>
  void make_engine(const SystemState& s, const Rule& rule) {
    engine.emplace(std::in_place_type<EventEngine<Rule>>, s, rule, engine_options);
  }

  std::uint64_t engine_events() {
    if (!engine) return 0;
    return with_engine(engine, [](auto& e) { return e.stats().events; });
  }

  void begin_stage() {
    SystemState s = engine ? with_engine(engine, [](auto& e) { return e.state(); }) : initial;
    ds.events_before += engine_events();
    const io::StageConfig& sc = stage_cfg();
    const double T = profile_temperature(s);
    const double density = static_cast<double>(s.size()) / (s.L * s.L * s.L);
    double a = sc.shear_rate.value;
    if (sc.shear_rate.energy_balance) {
      a = theory::energy_balance_shear_rate(density, T, sc.alpha);
      if (!std::isfinite(a)) {
        throw std::runtime_error(
            "stage '" + sc.name +
            "': the energy-balance shear rate is not finite at T = " + std::to_string(T));
      }
    }
    set_shear_rate(s, a);
    ds.alpha = sc.alpha;
    ds.tc = sc.tc;
    ds.shear_rate = a;
    ds.rule_kind = sc.tc > 0 ? 1 : 0;
    if (ds.rule_kind == 1) {
      make_engine(s, TCModel{sc.alpha, sc.tc});
    } else {
      make_engine(s, ConstantAlpha{sc.alpha});
    }
    ds.stage_start_collisions = s.collisions;
    ds.stage_start_time = s.time;
    ds.stage_start_temperature = T;
    ds.window_start = with_engine(engine, [](auto& e) { return e.accumulators(); });
    ds.last_temperature = T;
    ds.stage_begun = 1;
    sample();  // the stage's starting point (windowed quantities are NaN: empty window)
    if (cfg.output.every_time) {
      // Time samples continue from the stage's start (sampled just above).
      const auto k = static_cast<std::uint64_t>(std::floor(s.time / *cfg.output.every_time));
      ds.next_time_sample = std::max(ds.next_time_sample, k + 1);
    }
    if (!opt.quiet) {
      std::fprintf(stderr,
                   "[%s] alpha = %g%s, shear rate a = %.6g%s, T = %.6g, N = %zu, L = %.6g\n",
                   sc.name.c_str(), sc.alpha,
                   sc.tc > 0 ? (", TC model t_c = " + std::to_string(sc.tc)).c_str() : "", a,
                   sc.shear_rate.energy_balance ? " (energy balance)" : "", T, s.size(), s.L);
    }
  }

  bool stage_done(std::uint64_t c, double t) const {
    const io::StageConfig& sc = stage_cfg();
    if (sc.collisions) return c >= ds.stage_start_collisions + *sc.collisions;
    return t >= ds.stage_start_time + *sc.time;
  }

  enum class Outcome { kFinished, kInterrupted, kPaused };

  Outcome advance_stage() {
    const io::StageConfig& sc = stage_cfg();
    const io::OutputConfig& oc = cfg.output;
    progress.start_stage(sc.name, sc.collisions ? static_cast<double>(*sc.collisions) : *sc.time,
                         !sc.collisions);
    stage_cpu_start = cpu_seconds();
    const std::uint64_t trajectory_every = oc.trajectory_every_collisions
                                               ? oc.trajectory_every_collisions
                                               : oc.snapshot_every_collisions;
    // Progress granularity: collisions between checks of the clock (cheap; no output).
    const std::uint64_t chunk = std::max<std::uint64_t>(10000, 20 * particle_count);
    start_collapse_window();
    for (;;) {
      std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
      double t = with_engine(engine, [](auto& e) { return e.time(); });
      if (stage_done(c, t)) return Outcome::kFinished;
      std::uint64_t ctarget = c + chunk;
      double ttarget = std::numeric_limits<double>::infinity();
      if (sc.collisions) ctarget = std::min(ctarget, ds.stage_start_collisions + *sc.collisions);
      if (sc.time) ttarget = ds.stage_start_time + *sc.time;
      if (oc.every_time) {
        ttarget = std::min(ttarget, ds.next_time_sample * *oc.every_time);
      } else {
        ctarget = std::min(ctarget, next_multiple(c, oc.every_collisions));
      }
      ctarget = std::min({ctarget, next_multiple(c, oc.snapshot_every_collisions),
                          next_multiple(c, trajectory_every),
                          next_multiple(c, oc.checkpoint_every_collisions)});
      if (opt.stop_at_collisions && *opt.stop_at_collisions > c) {
        ctarget = std::min(ctarget, *opt.stop_at_collisions);
      }
      if (c >= limits.collisions || (limits.has_time && t >= limits.time)) return Outcome::kPaused;
      ctarget = std::min(ctarget, limits.collisions);
      if (limits.has_time) ttarget = std::min(ttarget, limits.time);
      const StopReason why =
          with_engine(engine, [&](auto& e) { return e.run(ctarget, ttarget, &stop_flag()); });
      c = with_engine(engine, [](auto& e) { return e.collisions(); });
      t = with_engine(engine, [](auto& e) { return e.time(); });
      if (why == StopReason::kSignal) return Outcome::kInterrupted;
      if (why == StopReason::kNoEvents) {
        std::fprintf(stderr, "[%s] no further collisions can happen; ending the stage\n",
                     sc.name.c_str());
        return Outcome::kFinished;
      }
      // A stop at the time target means the clock stands exactly there, even when t_base + t_local
      // rounds a hair below it: decide by which target was hit, not by comparing times.
      const bool at_time = why == StopReason::kTime;
      const double stage_end_time = sc.time ? ds.stage_start_time + *sc.time : kNaN;
      if (oc.every_time) {
        const double ts = ds.next_time_sample * *oc.every_time;
        if ((at_time && ttarget == ts) || t >= ts) {
          sample();
          ++ds.next_time_sample;
        }
      } else if (c % oc.every_collisions == 0) {
        sample();
      }
      if (oc.snapshot_every_collisions && c % oc.snapshot_every_collisions == 0) snapshot();
      if (trajectory_every && c % trajectory_every == 0) frame();
      if (oc.checkpoint_every_collisions && c % oc.checkpoint_every_collisions == 0) checkpoint();
      check_collapse();
      const double done = sc.collisions ? static_cast<double>(c - ds.stage_start_collisions)
                                        : t - ds.stage_start_time;
      progress.update(done, c, ds.last_temperature);
      if (opt.stop_at_collisions && c >= *opt.stop_at_collisions) {
        stop_flag() = SIGTERM;
        return Outcome::kInterrupted;
      }
      if (at_time && ttarget == stage_end_time) return Outcome::kFinished;
      // A collision limit is checked at the top (after the stage's end): the stage ends first.
      if (at_time && limits.has_time && ttarget == limits.time) return Outcome::kPaused;
    }
  }

  void end_stage() {
    sample();
    snapshot();
    frame();
    checkpoint();
    write_summary();
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    progress.finish_stage(c, ds.last_temperature, cpu_seconds() - stage_cpu_start);
  }

  // --- inelastic collapse (collapse_detector.hpp) --------------------------------------------
  // Observation only: a snapshot into the scratch and the grains' collision counters.

  double current_temperature() {
    take_snapshot();
    return observables::kinetic_temperature(snap).T;
  }

  void start_collapse_window() {
    if (ds.alpha >= 1.0) return;  // elastic collisions cannot collapse
    if (!collapse) collapse.emplace(particle_count, particle_count / (box * box * box));
    const double T = current_temperature();
    with_engine(engine, [&](auto& e) {
      collapse->start(e.collisions(), e.time(), collision_counts(e), T);
    });
  }

  // On collapse: write a sample, snapshot and frame of the collapsed state, then throw a
  // CollapseError (run() writes the checkpoint, summary and status "failed"; exit 1).
  void check_collapse() {
    if (ds.alpha >= 1.0 || !collapse) return;
    if (!collapse->due(with_engine(engine, [](auto& e) { return e.collisions(); }))) return;
    const double T = current_temperature();
    const std::optional<CollapseReport> r = with_engine(engine, [&](auto& e) {
      return collapse->check(e.collisions(), e.time(), collision_counts(e), T, e.shear_rate());
    });
    if (!r) return;
    sample();
    snapshot();
    frame();
    std::string where = "The state at the collapse is saved (" + (dir / "checkpoint.bin").string();
    if (cfg.output.xyz) {
      char name[64];
      std::snprintf(name, sizeof name, "snapshot_%012llu.xyz",
                    static_cast<unsigned long long>(r->collisions));
      where += ", " + (dir / "snapshots" / name).string();
    }
    where += "); status.json says \"failed\".";
    throw CollapseError(*r, collapse_message(*r, stage_cfg().name, ds.stage, ds.tc, where));
  }

  // --- outputs --------------------------------------------------------------------------------

  void take_snapshot() {
    with_engine(engine, [&](auto& e) { e.snapshot(snap); });
  }

  void sample() {
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    const double t = with_engine(engine, [](auto& e) { return e.time(); });
    if (c == ds.last_sample_collisions && t == ds.last_sample_time &&
        ds.stage == ds.last_sample_stage) {
      return;
    }
    take_snapshot();
    const Accumulators now = with_engine(engine, [](auto& e) { return e.accumulators(); });
    const Accumulators window = now - ds.window_start;
    const std::uint64_t events = ds.events_before + engine_events();
    sampler->measure(snap, window, SampleContext{ds.stage, ds.alpha, events});
    ds.window_start = now;
    ds.last_sample_collisions = c;
    ds.last_sample_time = t;
    ds.last_sample_stage = ds.stage;
    ds.last_temperature = sampler->temperature();

    std::vector<io::CsvCell> row;
    row.reserve(4 + sampler->values().size());
    row.emplace_back(c);
    row.emplace_back(events);
    row.emplace_back(t);
    row.emplace_back(static_cast<std::int64_t>(ds.stage));
    for (double v : sampler->values()) row.emplace_back(v);
    timeseries->write_row(row);
    ds.timeseries_rows = timeseries->rows();

    for (const observables::Profile* p : {&sampler->profile_y(), &sampler->profile_z()}) {
      const char* axis = p->axis == 1 ? "y" : "z";
      for (std::size_t b = 0; b < p->bins(); ++b) {
        profiles->write_row({c, t, static_cast<std::int64_t>(ds.stage), std::string(axis),
                             static_cast<std::int64_t>(b), p->center[b], p->count[b], p->density[b],
                             p->ux_lab[b], p->ux[b], p->uy[b], p->uz[b], p->T[b]});
      }
    }
    ds.profile_rows = profiles->rows();

    if (h5) {
      const auto& names = sampler->value_names();
      const auto& vals = sampler->values();
      auto find = [&](const std::string& name) {
        return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) -
                                        names.begin());
      };
      for (const char* scalar : {"T", "T_local", "Z", "collision_rate", "dissipation_rate"}) {
        h5->append_observable(scalar, c, t, vals[find(scalar)]);
      }
      const std::size_t it = find("Txx"), ip = find("Pxx"), im = find("px");
      h5->append_observable("temperature_tensor", c, t, std::span<const double>(&vals[it], 6));
      h5->append_observable("pressure_tensor", c, t, std::span<const double>(&vals[ip], 6));
      h5->append_observable("momentum", c, t, std::span<const double>(&vals[im], 3));
      for (const auto& set : sampler->modes()) {
        for (int f = 0; f < observables::kNumModeFields; ++f) {
          const double re_im[2] = {set.field[f].re(), set.field[f].im()};
          h5->append_observable(
              std::string("mode_") +
                  observables::mode_field_name(static_cast<observables::ModeField>(f)) + "_m" +
                  std::to_string(set.m),
              c, t, std::span<const double>(re_im, 2));
        }
      }
      for (const observables::Profile* p : {&sampler->profile_y(), &sampler->profile_z()}) {
        const std::string stem = std::string("profile_") + (p->axis == 1 ? "y" : "z") + "_";
        h5->append_observable(stem + "density", c, t, p->density);
        h5->append_observable(stem + "ux", c, t, p->ux_lab);
        h5->append_observable(stem + "T", c, t, p->T);
      }
    }
  }

  void snapshot() {
    if (!cfg.output.xyz) return;
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    if (c == ds.last_snapshot_collisions) return;
    take_snapshot();
    char name[64];
    std::snprintf(name, sizeof name, "snapshot_%012llu.xyz", static_cast<unsigned long long>(c));
    io::XyzInfo info = {{"Stage", stage_cfg().name},
                        {"Alpha", std::to_string(ds.alpha)},
                        {"Seed", std::to_string(cfg.system.seed)},
                        {"Version", kVersion}};
    io::write_xyz(dir / "snapshots" / name, snap, info);
    ds.last_snapshot_collisions = c;
    ++ds.snapshots;
  }

  void frame() {
    if (!h5) return;
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    if (c == ds.last_frame_collisions) return;
    take_snapshot();
    h5->append_frame(snap);
    ds.last_frame_collisions = c;
  }

  void flush_outputs() {
    if (timeseries) timeseries->flush();
    if (profiles) profiles->flush();
    if (h5) h5->flush();
  }

  // Flush and fsync: after a power loss the outputs still hold what the checkpoint expects.
  void sync_outputs() {
    if (timeseries) timeseries->sync();
    if (profiles) profiles->sync();
    if (h5) h5->sync();
  }

  void checkpoint() {
    if (!ds.stage_begun) return;
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    sync_outputs();  // outputs on disk first, so they always hold what the checkpoint expects
    io::CheckpointBuilder b;
    b.put("config", config_toml);
    b.put("driver", ds);
    if (h5) {
      b.put("h5md_counts", h5->counts().serialize());
      // Its size now (after the fsync): a resume refuses a shorter file as damaged and tells
      // it from one cut off by a later failed write (H5mdWriter::resume).
      const std::uint64_t bytes = fs::file_size(h5->path());
      b.put("h5md_bytes", bytes);
    }
    with_engine(engine, [&](auto& e) { put_engine_image(b, e.image()); });
    b.write(dir / "checkpoint.bin");
    ds.last_checkpoint_collisions = c;
  }

  // status.json: what a workflow (reproduce, sweeps) checks to know a run is complete.
  void write_status(const std::string& state, const std::string& message = "") {
    nlohmann::ordered_json j;
    j["state"] = state;  // running, interrupted, failed, finished
    std::uint64_t c = 0;
    double t = 0;
    if (engine) {
      c = with_engine(engine, [](auto& e) { return e.collisions(); });
      t = with_engine(engine, [](auto& e) { return e.time(); });
    }
    j["collisions"] = c;
    j["time"] = t;
    j["stage"] = ds.stage;
    j["stages"] = cfg.stages.size();
    if (!opt.command_line.empty()) j["command"] = opt.command_line;
    if (!message.empty()) j["message"] = message;
    io::write_json_atomic(dir / "status.json", j);
    status_running = state == "running";
  }

  void write_summary() {
    flush_outputs();
    write_summary_json(dir, cfg, particle_count, box);
  }

  // --- resume ---------------------------------------------------------------------------------

  void load_checkpoint() {
    const io::CheckpointReader r(dir / "checkpoint.bin");
    if (r.get_string("config") != config_toml) {
      throw SetupError("checkpoint " + (dir / "checkpoint.bin").string() +
                       ": it was written for another configuration than " +
                       (dir / "config.toml").string());
    }
    ds = r.get<DriverState>("driver");
    if (ds.format != kDriverFormat) {
      throw SetupError("checkpoint " + (dir / "checkpoint.bin").string() + ": driver format " +
                       std::to_string(ds.format) + ", this build reads " +
                       std::to_string(kDriverFormat));
    }
    EngineImage img;
    try {
      img = get_engine_image(r, "checkpoint " + (dir / "checkpoint.bin").string());
    } catch (const std::runtime_error& err) {
      throw SetupError(err.what());
    }
    const std::size_t n = img.particles.size();
    particle_count = n;
    box = img.le.L;
    if (ds.rule_kind == 1) {
      engine.emplace(std::in_place_type<EventEngine<TCModel>>, img, TCModel{ds.alpha, ds.tc},
                     engine_options);
    } else {
      engine.emplace(std::in_place_type<EventEngine<ConstantAlpha>>, img, ConstantAlpha{ds.alpha},
                     engine_options);
    }
    // Cut every output back to what it held at the checkpoint, then append.
    timeseries.emplace(io::CsvWriter::resume(
        dir / "timeseries.csv",
        Sampler(n, cfg.output.profile_bins, cfg.output.local_flow_bins, cfg.output.modes).columns(),
        ds.timeseries_rows));
    profiles.emplace(
        io::CsvWriter::resume(dir / "profiles.csv", profile_columns(), ds.profile_rows));
    if (cfg.output.h5md) {
      // Copy what the checkpoint expects into a fresh file (robust even after SIGKILL).
      const std::uint64_t bytes = r.has("h5md_bytes") ? r.get<std::uint64_t>("h5md_bytes") : 0;
      h5.emplace(io::H5mdWriter::resume(dir / "trajectory.h5", n,
                                        io::H5mdCounts::parse(r.get_string("h5md_counts")),
                                        bytes));
    }
  }

  // --- top level ------------------------------------------------------------------------------

  int run() {
    StopSignalGuard guard;
    stop_flag() = 0;
    if (!status_running) write_status("running");
    try {
      while (ds.stage < static_cast<std::int32_t>(cfg.stages.size())) {
        if (!ds.stage_begun) begin_stage();
        const Outcome outcome = advance_stage();
        if (outcome == Outcome::kPaused) {
          flush_outputs();
          return kPausedExit;
        }
        if (outcome == Outcome::kInterrupted) {
          checkpoint();
          write_summary();
          write_status("interrupted");
          const int sig = stop_flag();
          if (!opt.quiet) {
            std::fprintf(stderr,
                         "\nstopped by signal %d: checkpoint written to %s; continue with "
                         "granshear run --resume %s\n",
                         sig, (dir / "checkpoint.bin").c_str(), dir.c_str());
          }
          return 128 + sig;
        }
        end_stage();
        ++ds.stage;
        ds.stage_begun = 0;
        if (limits.stage_end && ds.stage < static_cast<std::int32_t>(cfg.stages.size())) {
          flush_outputs();
          return kStageEndExit;
        }
      }
      write_summary();
      if (timeseries) timeseries->sync();
      if (profiles) profiles->sync();
      if (h5) h5->sync();
      write_status("finished");
      return 0;
    } catch (const std::exception& e) {
      // Save what can be saved, then report the original problem. A checkpoint is written only
      // where the state is known to be consistent: a CollapseError is thrown between two chunks,
      // after that point's outputs. After any other error (a full disk in the middle of a
      // sample, an engine error in the middle of an event) the last periodic checkpoint stays:
      // a resume repeats the work since then and writes exactly what an uninterrupted run
      // writes. Each step on its own, so that status.json says "failed" whatever else fails.
      try {
        if (ds.stage_begun && dynamic_cast<const CollapseError*>(&e)) checkpoint();
      } catch (...) {
      }
      try {
        write_summary();
      } catch (...) {
      }
      try {
        write_status("failed", e.what());
      } catch (...) {
      }
      throw;
    }
  }

  // --- finer control (the Python interface) ---------------------------------------------------

  void ensure_begun() {
    if (ds.stage < static_cast<std::int32_t>(cfg.stages.size()) && !ds.stage_begun) begin_stage();
  }

  bool finished() const { return ds.stage >= static_cast<std::int32_t>(cfg.stages.size()); }

  // A window start taken in the engine before a rebuild, carried over to the new engine (whose
  // sums restart at zero): the window keeps its length and contents across the rebuild.
  static Accumulators carry_window(const Accumulators& start, const Accumulators& old_now,
                                   const Accumulators& new_now) {
    const Accumulators w = old_now - start;
    Accumulators s = new_now;
    s.collisions = new_now.collisions - w.collisions;
    s.energy_loss = new_now.energy_loss - w.energy_loss;
    s.virial = new_now.virial - w.virial;
    s.kinetic = new_now.kinetic - w.kinetic;
    s.time = new_now.time - w.time;
    return s;
  }

  void change(std::optional<double> alpha, std::optional<double> tc,
              std::optional<io::ShearRate> rate) {
    ensure_begun();
    if (finished()) {
      throw std::logic_error("the schedule is finished (all " + std::to_string(cfg.stages.size()) +
                             " stages run): there is no stage left to change");
    }
    const double new_alpha = alpha ? *alpha : ds.alpha;
    const double new_tc = tc ? *tc : ds.tc;
    if (!(new_alpha > 0 && new_alpha <= 1)) {
      throw io::ConfigError(
          "alpha", "alpha = " + std::to_string(new_alpha) + " is out of range: must be in (0, 1]");
    }
    if (!(new_tc >= 0 && std::isfinite(new_tc))) {
      throw io::ConfigError("tc", "tc = " + std::to_string(new_tc) +
                                      " is out of range: must be a finite number >= 0 (0 = off)");
    }
    SystemState s = with_engine(engine, [](auto& e) { return e.state(); });
    const Accumulators old_now = with_engine(engine, [](auto& e) { return e.accumulators(); });
    double a = ds.shear_rate;
    if (rate) {
      a = rate->value;
      if (rate->energy_balance) {
        const double density = static_cast<double>(s.size()) / (s.L * s.L * s.L);
        a = theory::energy_balance_shear_rate(density, profile_temperature(s), new_alpha);
      }
      if (!std::isfinite(a)) {
        throw io::ConfigError("shear_rate", "shear_rate = " + std::to_string(a) +
                                                " is not allowed: must be a finite number");
      }
      if (a != 0 && s.shear_rate == 0 && s.strain == 0) {
        // The cell grid of an unsheared start may be too small for sheared cell widths.
        ShearedCellGrid probe;
        try {
          probe.init(s.L, true, 1.0, 1);
        } catch (const std::invalid_argument& e) {
          throw io::ConfigError("shear_rate", std::string("shear_rate: ") + e.what());
        }
      }
    }
    ds.events_before += engine_events();
    set_shear_rate(s, a);
    ds.alpha = new_alpha;
    ds.tc = new_tc;
    ds.shear_rate = a;
    ds.rule_kind = new_tc > 0 ? 1 : 0;
    if (ds.rule_kind == 1) {
      make_engine(s, TCModel{new_alpha, new_tc});
    } else {
      make_engine(s, ConstantAlpha{new_alpha});
    }
    const Accumulators new_now = with_engine(engine, [](auto& e) { return e.accumulators(); });
    ds.window_start = carry_window(ds.window_start, old_now, new_now);
    if (observe_stage == ds.stage && observe_events_before != kNone) {
      observe_start = carry_window(observe_start, old_now, new_now);
      observe_events_before = ds.events_before;
    }
    collapse.reset();
  }

  Simulation::Observation observe(bool restart_window) {
    ensure_begun();
    take_snapshot();
    const Accumulators now = with_engine(engine, [](auto& e) { return e.accumulators(); });
    if (observe_stage != ds.stage || observe_events_before != ds.events_before) {
      observe_start = now;  // a new engine since the last call: the window starts now
    }
    if (!observe_sampler) {
      observe_sampler = std::make_unique<Sampler>(particle_count, cfg.output.profile_bins,
                                                  cfg.output.local_flow_bins, cfg.output.modes);
    }
    const Accumulators window = now - observe_start;
    observe_sampler->measure(snap, window,
                             SampleContext{ds.stage, ds.alpha, ds.events_before + engine_events()});
    if (restart_window) observe_start = now;
    observe_stage = ds.stage;
    observe_events_before = ds.events_before;
    Simulation::Observation o;
    o.names = observe_sampler->value_names();
    o.values = observe_sampler->values();
    o.profile_y = observe_sampler->profile_y();
    o.profile_z = observe_sampler->profile_z();
    o.modes = observe_sampler->modes();
    o.window = window;
    return o;
  }
};

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;
Simulation::~Simulation() = default;

const io::RunConfig& Simulation::config() const {
  return impl_->cfg;
}

int Simulation::run() {
  return impl_->run();
}

Simulation::Pause Simulation::run_until(const Limits& limits) {
  impl_->limits = limits;
  impl_->last_signal = 0;
  int rc = 0;
  try {
    rc = impl_->run();
  } catch (...) {
    impl_->limits = Limits{};
    throw;
  }
  impl_->limits = Limits{};
  if (rc == Impl::kPausedExit) return Pause::kLimit;
  if (rc == Impl::kStageEndExit) return Pause::kStageEnd;
  if (rc != 0) {
    impl_->last_signal = rc - 128;
    return Pause::kInterrupted;
  }
  return Pause::kFinished;
}

int Simulation::interrupted_signal() const {
  return impl_->last_signal;
}

Simulation::Status Simulation::status() {
  Impl& m = *impl_;
  m.ensure_begun();
  Status st;
  st.collisions = with_engine(m.engine, [](auto& e) { return e.collisions(); });
  st.time = with_engine(m.engine, [](auto& e) { return e.time(); });
  st.events = m.ds.events_before + m.engine_events();
  st.stage = m.ds.stage;
  st.stages = static_cast<int>(m.cfg.stages.size());
  st.finished = m.finished();
  if (!st.finished) st.stage_name = m.cfg.stages[m.ds.stage].name;
  st.alpha = m.ds.alpha;
  st.tc = m.ds.tc;
  st.shear_rate = with_engine(m.engine, [](auto& e) { return e.shear_rate(); });
  st.box = with_engine(m.engine, [](auto& e) { return e.box(); });
  st.particles = with_engine(m.engine, [](auto& e) { return e.size(); });
  return st;
}

Snapshot Simulation::snapshot() {
  impl_->ensure_begun();
  return with_engine(impl_->engine, [](auto& e) { return e.snapshot(); });
}

Simulation::Observation Simulation::observe(bool restart_window) {
  return impl_->observe(restart_window);
}

void Simulation::change(std::optional<double> alpha, std::optional<double> tc,
                        std::optional<io::ShearRate> shear_rate) {
  impl_->change(alpha, tc, shear_rate);
}

void Simulation::write_checkpoint() {
  impl_->ensure_begun();
  impl_->checkpoint();
  impl_->write_summary();
}

const std::filesystem::path& Simulation::out_dir() const {
  return impl_->dir;
}

Simulation Simulation::create(io::RunConfig config, const RunOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->cfg = std::move(config);
  impl->opt = options;
  impl->dir = options.out_dir;
  impl->build_initial_state();
  // The command line (with its output path) goes to status.json, not config.toml, so that two
  // runs of the same configuration have identical outputs wherever they are written.
  impl->config_toml = io::to_toml(impl->cfg);
  impl->set_engine_options();
  impl->make_sampler();
  impl->prepare_directory();
  impl->open_outputs_fresh();
  return Simulation(std::move(impl));
}

Simulation Simulation::resume(const RunOptions& options,
                              const std::optional<io::RunConfig>& expected) {
  auto impl = std::make_unique<Impl>();
  impl->opt = options;
  impl->dir = options.out_dir;
  const fs::path cfg_path = impl->dir / "config.toml";
  const bool have_checkpoint = fs::exists(impl->dir / "checkpoint.bin");
  if (!have_checkpoint && !fs::exists(cfg_path)) {
    throw SetupError("cannot resume: no checkpoint.bin and no config.toml in '" +
                     impl->dir.string() + "' (not the output directory of a granshear run)");
  }
  impl->config_toml = io::read_file(cfg_path);
  impl->cfg = io::parse_config(impl->config_toml, {}, cfg_path.string(), impl->dir);
  if (expected && !(*expected == impl->cfg)) {
    throw SetupError("cannot resume '" + impl->dir.string() +
                     "': the configuration given differs from the one the run was started with (" +
                     cfg_path.string() + ")");
  }
  impl->set_engine_options();
  if (!have_checkpoint) {
    // Stopped (e.g. killed) before its first checkpoint: there is nothing to continue, and a run
    // is a pure function of its configuration, so it starts again in place from config.toml.
    impl->build_initial_state();
    impl->make_sampler();
    std::error_code ec;
    fs::create_directories(impl->dir / "snapshots", ec);
    impl->open_outputs_fresh();
    return Simulation(std::move(impl));
  }
  impl->load_checkpoint();
  impl->make_sampler();
  return Simulation(std::move(impl));
}

}  // namespace granshear::simulation
