#include "simulation/simulation.hpp"

#include <fmt/format.h>
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <variant>
#include <vector>

#include "engine/disk_engine.hpp"
#include "engine/event_engine.hpp"
#include "engine/initial_state.hpp"
#include "engine/mixture_engine.hpp"
#include "engine/mixture_state.hpp"
#include "engine/rough_engine.hpp"
#include "engine/shell_engine.hpp"
#include "granshear/version.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/csv.hpp"
#include "io/h5md.hpp"
#include "io/json.hpp"
#include "io/mixture_xyz.hpp"
#include "io/number_format.hpp"
#include "io/state_file.hpp"
#include "io/xyz.hpp"
#include "observables/temperature.hpp"
#include "rules/registry.hpp"
#include "simulation/collapse_detector.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "simulation/progress.hpp"
#include "simulation/run_lock.hpp"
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

// The peak resident memory of this process so far, in bytes (getrusage; Linux reports ru_maxrss
// in KiB): what the run costs the machine, the engine and everything around it.
double peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);
}

// Blocks of 1 MiB and more (an engine's arrays, a state at a stage change, the pieces of a
// checkpoint) are mapped on their own and given back to the system when freed. By default glibc
// raises this threshold to the size of the largest block freed (up to 32 MiB), so that after
// the first stage change the arrays of 10^6 grains (24 MB each) come from the heap, which keeps
// them once freed: measured at N = 10^6, a peak of 264 MB instead of 230 MB (4 MiB: 246 MB).
void give_back_large_blocks() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 1 << 20);
    return true;
  }();
  (void)done;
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
  // The rule's index in `Rules` (0 constant alpha, 1 TC model, ...). Read only from checkpoints
  // that have no "rule" section (written before the registry): there 0 or 1 with alpha and tc.
  std::int32_t rule_kind = 0;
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

// One engine type per collision rule (rules/registry.hpp) and grain model (rules/grain_model.hpp).
template <class Rule>
using Engine = EventEngine<Rule>;
// The rough, disk, mixture and neighbour-shell engines are compiled in their own units
// (engine/rough_engine.hpp and engine/walled_engine.hpp say why).
template <class V1, class V2>
struct JoinVariants;
template <class... A, class... B>
struct JoinVariants<std::variant<A...>, std::variant<B...>> {
  using type = std::variant<A..., B...>;
};
using AnyEngine = JoinVariants<
    JoinVariants<Rules::Apply3<Engine, RoughEngine, DiskEngine>, Rules::Apply<MixtureEngine>>::type,
    Rules::Apply<ShellEngine>>::type;

// engine.neighbour_shells = "auto" picks the neighbour-shell engine (docs/engine.md) for smooth
// 3-D spheres of one size at number densities from this one on: the crossover of the shell and
// cell engines' collisions per CPU second (BENCHMARKS.md, "Neighbour shells for dense fluids":
// shells / cells 0.66 at n = 0.5, 1.05-1.5 at n = 0.85-0.95; docs/engine.md, "Choosing the
// engine by density": 0.85 at n = 0.7, 0.90-1.18 at 0.8 elastic and 1.02 sheared).
constexpr double kShellsAutoDensity = 0.8;

// Dispatch once per call on the rule type; the event loop itself is a template instance.
template <class F>
decltype(auto) with_engine(std::optional<AnyEngine>& e, F&& f) {
  if (!e) throw std::logic_error("simulation: no engine");
  return std::visit([&](auto& eng) -> decltype(auto) { return f(eng); }, *e);
}

// Engines that give their snapshot a piece of rows at a time (EventEngine::snapshot_rows).
template <class E>
concept SnapshotInRows = requires(const E& e, Snapshot& s) {
  e.snapshot_rows(std::size_t{}, std::size_t{}, s);
};

// An engine's state, the engine giving its memory back as it goes where it can
// (EventEngine::release_state; the engines behind walled_engine.hpp copy it).
template <class E>
SystemState give_up_state(E& e) {
  if constexpr (requires { e.release_state(); }) {
    return e.release_state();
  } else {
    return e.state();
  }
}

// The rule in the stage's start line: as before for constant alpha and the TC model, the name and
// parameters for other rules.
// The file name of the snapshot taken after c collisions (sorts by collisions).
std::string snapshot_name(std::uint64_t c) {
  return fmt::format("snapshot_{:012}.xyz", c);
}

std::string rule_note(const AnyRule& rule) {
  if (const auto* tc = std::get_if<TCModel>(&rule)) {
    return tc->tc > 0 ? ", TC model t_c = " + std::to_string(tc->tc) : "";
  }
  if (std::holds_alternative<ConstantAlpha>(rule)) return "";
  return std::visit(
      [](const auto& r) {
        std::string s = ", rule " + std::string(r.name);
        for (const auto& p : r.parameters()) {
          if (p.key == "alpha") continue;
          s += fmt::format(" {} = {:g}", p.key, r.*p.member);
        }
        return s;
      },
      rule);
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
  st.omega = s.omega;
  st.diameter = s.diameter;
  st.mass = s.mass;
  st.species = s.species;
  return st;
}

// The distinct species labels (>= 0, ascending) of a mixture's grains.
std::vector<std::int32_t> species_labels(const std::vector<std::int32_t>& species) {
  std::vector<std::int32_t> out;
  for (std::int32_t k : species) {
    if (k >= 0) out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

struct Simulation::Impl {
  // First member, so released last: after every output has been closed (run_lock.hpp).
  std::optional<RunLock> lock;
  io::RunConfig cfg;
  RunOptions opt;
  std::string config_toml;
  fs::path dir;
  SystemState initial;  // stage 0's starting state (fresh runs only)
  std::optional<AnyEngine> engine;
  EngineOptions engine_options;
  // The neighbour-shell engine (true) or the cell engine: chosen from engine.neighbour_shells
  // at a fresh start (choose_engine), taken from the checkpoint at a resume.
  bool shells = false;
  DriverState ds;
  std::optional<io::CsvWriter> timeseries, profiles;
  std::optional<io::H5mdWriter> h5;
  std::unique_ptr<Sampler> sampler;
  Progress progress{true};
  double stage_cpu_start = 0;
  Snapshot snap;                             // scratch (empty between uses)
  std::optional<CollapseDetector> collapse;  // watches the stage for inelastic collapse
  // The crystalline order at each finished stage's end (kept in the checkpoint).
  std::vector<StageOrder> stage_orders;

  std::size_t particle_count = 0;
  double box = 0;
  // Mixtures (docs/mixtures.md): the grains' diameters, masses and species labels (by original
  // id, as the snapshots have them), for the sampler and the H5MD writer; empty otherwise.
  std::vector<double> grain_diameter, grain_mass;
  std::vector<std::int32_t> grain_species;

  // status.json (write_status): rewritten at the start, at every checkpoint, at most every
  // opt.status_every_seconds during a stage (from the progress check between chunks, never inside
  // the event loop) and at the end.
  double started_unix = unix_time_now();
  std::chrono::steady_clock::time_point status_clock{};  // the last update
  std::chrono::steady_clock::time_point rate_clock{};    // the start of the rate's window
  std::uint64_t rate_collisions = 0;
  double status_rate = kNaN;  // collisions per wall-clock second (windows of 0.5 s at least)
  nlohmann::ordered_json checkpoint_info;  // the last checkpoint written (or resumed from)
  nlohmann::ordered_json resumed_from;     // where this process resumed, if it did
  std::string started_with;                // the command of the run's fresh start
  // --resume of a run whose checkpoint is at the end of its last stage: nothing to run.
  bool already_complete = false;  // status.json said "finished": nothing is touched
  bool finalize_only = false;     // killed before status "finished": write summary and status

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
    engine_options.shell_skin = cfg.engine.shell_skin;
  }

  // A fresh run's engine (after build_initial_state: N and the box are known). "on" has been
  // checked against the grain model by the configuration already.
  void choose_engine() {
    const std::string& v = cfg.engine.neighbour_shells;
    const bool one_size_spheres = cfg.system.dimension == 3 && !cfg.system.rough() &&
                                  !cfg.system.mixture() && grain_diameter.empty();
    if (v == "on") {
      shells = true;
    } else if (v == "off" || !one_size_spheres) {
      shells = false;
    } else {
      shells = static_cast<double>(particle_count) / (box * box * box) >= kShellsAutoDensity;
    }
    if (!shells) return;
    // The shells' grid has cells of sigma + skin (4 or more per side): a box too small for it
    // keeps the cell engine ("auto") or is refused ("on").
    bool sheared = initial.shear_rate != 0 || initial.strain != 0;
    for (const auto& st : cfg.stages) {
      sheared = sheared || st.shear_rate.energy_balance || st.shear_rate.value != 0;
    }
    ShearedCellGrid probe;
    try {
      probe.init(box, sheared, 1.0 + cfg.engine.shell_skin, 1);
    } catch (const std::invalid_argument& e) {
      if (v != "on") {
        shells = false;
        return;
      }
      throw io::ConfigError("engine.neighbour_shells",
                            std::string("config: engine.neighbour_shells = 'on': the box is too "
                                        "small for the neighbour shells (cells of sigma + "
                                        "shell_skin): ") +
                                e.what() + "; use 'off' or 'auto', or a larger system");
    }
  }
  const char* engine_name() const { return shells ? "shells" : "cells"; }

  std::unique_ptr<Sampler> new_sampler() const {
    return std::make_unique<Sampler>(
        particle_count, cfg.output.profile_bins, cfg.output.local_flow_bins, cfg.output.modes,
        cfg.system.rough(), cfg.system.dimension, species_labels(grain_species));
  }

  void make_sampler() {
    sampler = new_sampler();
    progress = Progress(!opt.quiet);
  }

  // Moment of inertia of a grain (m = sigma = 1): q / 4 for rough spheres, 0 for smooth ones.
  double inertia() const { return cfg.system.rough() ? cfg.system.inertia_q / 4 : 0.0; }
  // The tangential restitution of the current stage (NaN for smooth spheres).
  double stage_beta() const { return cfg.system.rough() ? stage_cfg().beta : kNaN; }

  // The state system.init_file holds (an XYZ snapshot or an H5MD trajectory's last frame); what
  // is wrong with the file is an error of that key (exit 2).
  io::XyzFrame read_init_file() const {
    const std::string& file = *cfg.system.init_file;
    try {
      return io::read_state_file(file, cfg.system.dimension);
    } catch (const io::Error& e) {
      throw io::ConfigError("system.init_file",
                            "config: system.init_file '" + file + "': " + e.what());
    }
  }

  // A mixture's initial state (docs/mixtures.md section 3): from the file's radius (masses,
  // species_index) columns, or the grains of the configuration placed at random at a low
  // packing fraction and compressed by Lubachevsky-Stillinger growth to the box of the
  // configuration.
  void build_mixture_state() {
    if (cfg.system.init_file) {
      const std::string& file = *cfg.system.init_file;
      const io::XyzFrame f = read_init_file();
      if (f.radius.size() != f.snapshot.size()) {
        throw io::ConfigError(
            "system.init_file",
            "config: system.init_file '" + file +
                "' has no radius column (XYZ: Properties=...:radius:R:1; H5MD: "
                "/particles/all/radius): model = \"mixture\" needs each grain's radius (and "
                "takes its mass from a masses:R:1 column or mass dataset, else diameter^3); "
                "granshear's mixture snapshots and trajectories have them");
      }
      try {
        initial = io::mixture_state_from_xyz(f);
      } catch (const io::XyzError& e) {
        throw io::ConfigError("system.init_file",
                              "config: system.init_file '" + file + "': " + e.what());
      }
      io::resolve_initial_state(cfg, f.snapshot);
      initial.time = 0;
      initial.collisions = 0;
      check_initial_state(file);
    } else {
      const io::MixtureGrains g = io::mixture_grains(cfg.system);
      double volume = 0;  // of the grains
      for (double d : g.diameter) volume += M_PI / 6.0 * d * d * d;
      const double N = static_cast<double>(g.diameter.size());
      const double L = cfg.system.box       ? *cfg.system.box
                       : cfg.system.density ? std::cbrt(N / *cfg.system.density)
                                            : std::cbrt(volume / *cfg.system.packing_fraction);
      const double packing = volume / (L * L * L);
      const std::string key = cfg.system.box       ? "system.box"
                              : cfg.system.density ? "system.density"
                                                   : "system.packing_fraction";
      GrowthOptions grow;
      grow.temperature = cfg.system.temperature;
      grow.rate = cfg.system.growth_rate;
      grow.seed = cfg.system.seed;
      GrowthReport rep;
      try {
        // compressed_mixture() with the box side kept exactly: placement at the packing
        // fraction kPlacementPacking (diameters scaled down), Maxwell velocities, growth.
        const double start = std::min(packing, kPlacementPacking);
        const double shrink = std::cbrt(start / packing);
        std::vector<double> d0 = g.diameter;
        for (double& d : d0) d *= shrink;
        initial = random_placement(d0, g.mass, g.species, L, cfg.system.seed);
        mixture_velocities(initial, cfg.system.temperature, cfg.system.seed + 1);
        if (start < packing) {
          rep = grow_to_packing(initial, packing, grow);
        } else {
          rep.packing = packing_fraction(initial);
        }
        initial.diameter = g.diameter;
      } catch (const std::exception& e) {
        throw io::ConfigError(
            key, "config: " + key + ": the initial state of the mixture (packing fraction " +
                     fmt::format("{:.4g}", packing) + ") could not be made: " + e.what());
      }
      if (!opt.quiet) {
        fmt::print(stderr,
                   "granshear run: mixture of {} grains placed at packing fraction {:.3g} and "
                   "grown to {:.4g} ({} stages, {} collisions)\n",
                   g.diameter.size(), std::min(packing, kPlacementPacking), rep.packing, rep.stages,
                   rep.collisions);
      }
      // A continuous size distribution (every label -1): no species rows.
      if (initial.species.size() == initial.size()) {
        bool any = false;
        for (std::int32_t k : initial.species) any = any || k >= 0;
        if (!any) initial.species.clear();
      }
    }
    particle_count = initial.size();
    box = initial.L;
    grain_diameter = initial.diameter;
    grain_mass = initial.mass;
    grain_species = initial.species;
  }

  void build_initial_state() {
    if (cfg.system.mixture()) {
      build_mixture_state();
    } else if (cfg.system.init_file) {
      // Hard disks (dimension 2): a 2-D file (pbc "T T F", every z and v_z 0).
      const Snapshot s = read_init_file().snapshot;
      io::resolve_initial_state(cfg, s);
      initial = state_from_snapshot(s);
      initial.time = 0;
      initial.collisions = 0;
      check_initial_state(*cfg.system.init_file);
      // Rough spheres: the file's spins if it has them, else Maxwell spins.
      if (cfg.system.rough() && initial.omega.empty()) {
        maxwell_spins(initial, cfg.system.initial_rotational_temperature(), inertia(),
                      cfg.system.seed);
      }
      if (!cfg.system.rough()) initial.omega.clear();
    } else if (cfg.system.dimension == 2) {  // hard disks (docs/two-dimensions.md)
      const std::int64_t N = *cfg.system.N;
      const double density =
          cfg.system.density ? *cfg.system.density : N / (*cfg.system.box * *cfg.system.box);
      initial = cfg.system.lattice == "square" ? square_lattice(N, density)
                                               : hexagonal_lattice(N, density);
      maxwell_velocities(initial, cfg.system.temperature, cfg.system.seed, 2);
    } else {
      const std::int64_t N = *cfg.system.N;
      const double density =
          cfg.system.density ? *cfg.system.density : N / std::pow(*cfg.system.box, 3);
      initial = fcc_lattice(N, density);
      maxwell_velocities(initial, cfg.system.temperature, cfg.system.seed);
      if (cfg.system.rough()) {
        maxwell_spins(initial, cfg.system.initial_rotational_temperature(), inertia(),
                      cfg.system.seed);
      }
    }
    if (!cfg.system.mixture()) {
      particle_count = initial.size();
      box = initial.L;
    }
    // The cell grid needs at least 4 cells per side (sheared widths if any stage shears), each
    // at least the largest contact distance wide (the largest diameter of a mixture).
    bool sheared = initial.shear_rate != 0 || initial.strain != 0;
    for (const auto& st : cfg.stages) {
      sheared = sheared || st.shear_rate.energy_balance || st.shear_rate.value != 0;
    }
    ShearedCellGrid probe;
    try {
      probe.init(box, sheared, largest_diameter(), 1);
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
      const std::string d = fmt::format("{:.10g}", o->distance);
      if (!initial.diameter.empty()) {
        throw io::ConfigError(
            "system.init_file",
            "config: system.init_file '" + file + "': grains " + std::to_string(o->i) + " and " +
                std::to_string(o->j) + " overlap (centre distance " + d + " < contact distance " +
                fmt::format("{:.10g}", o->contact) +
                " = the sum of their radii, Lees-Edwards minimum image); hard spheres must not "
                "overlap: fix the state (or the radius column) in that file");
      }
      throw io::ConfigError(
          "system.init_file",
          "config: system.init_file '" + file + "': grains " + std::to_string(o->i) + " and " +
              std::to_string(o->j) + " overlap (centre distance " + d +
              " < sigma = 1, Lees-Edwards minimum image); hard spheres must not overlap: fix "
              "the state (or the box side Lattice= and LeesEdwardsOffset=) in that file");
    }
  }

  // The largest contact distance: the largest diameter of a mixture, sigma = 1 otherwise.
  double largest_diameter() const {
    return grain_diameter.empty() ? 1.0
                                  : *std::max_element(grain_diameter.begin(), grain_diameter.end());
  }

  bool holds_run() const {
    return fs::exists(dir / "checkpoint.bin") || fs::exists(dir / "checkpoint.prev.bin") ||
           fs::exists(dir / "config.toml");
  }

  void refuse_existing_run() const {
    throw SetupError("output directory '" + dir.string() +
                     "' already holds a run; continue it with --resume " + dir.string() +
                     " or choose another --out");
  }

  void prepare_directory() {
    std::error_code ec;
    if (holds_run()) {
      // A run that is still being written is named as such (RunLock::acquire throws).
      lock = RunLock::acquire(dir, opt.command_line);
      refuse_existing_run();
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
    // One writer per run directory, from here to the end of the process. Checked again under
    // the lock: another run may have started here since the check above.
    lock = RunLock::acquire(dir, opt.command_line);
    if (holds_run()) refuse_existing_run();
    note_lock_takeover();
  }

  // A lock file naming a process that ended without releasing it (killed): say whose it was.
  // A holder on another host is refused, even though its flock is free, while its status.json
  // says it is running and was updated within the last minute: a file system whose locks do
  // not reach across hosts would let two writers in otherwise.
  void note_lock_takeover() {
    if (!lock || !lock->previous() || lock->previous()->pid <= 0) return;
    const LockHolder h = *lock->previous();  // a copy: the lock may be given back below
    double age = -1;  // seconds since that run's last status update, if it says "running"
    if (h.host != host_name()) {
      try {
        const nlohmann::ordered_json st = io::read_json(dir / "status.json");
        if (st.value("state", "") == "running" && st.value("host", "") == h.host &&
            st.value("pid", 0L) == h.pid) {
          age = unix_time_now() - st.value("last_update_unix", 0.0);
        }
      } catch (const std::exception&) {
        // No readable status.json: nothing suggests that run is alive.
      }
    }
    if (age >= 0 && age < 60) {
      lock->give_back();
      lock.reset();
      const std::string a = fmt::format("{:.0f}", age);
      throw SetupError(
          "run directory '" + dir.string() + "' may be in use: " + run_lock_path(dir).string() +
          " names a run on another host (" + h.describe() + ") whose status.json was updated " + a +
          " s ago, although its lock is free here (a file system whose locks do "
          "not reach across hosts?); check that run (e.g. with squeue) and try "
          "again when it has ended");
    }
    fmt::print(stderr,
               "granshear run: note: taking over {} from a run that ended without releasing "
               "it ({})\n",
               run_lock_path(dir).string(), h.describe());
  }

  void open_outputs_fresh() {
    io::write_file_atomic(dir / "config.toml", config_toml);
    timeseries.emplace(dir / "timeseries.csv", sampler->columns());
    profiles.emplace(dir / "profiles.csv", profile_columns());
    if (cfg.output.h5md) {
      io::H5mdMetadata meta;
      // A person ([meta] author, $GRANSHEAR_AUTHOR or the login name), not the program.
      meta.author = io::h5md_author(cfg.meta.count("author") ? cfg.meta.at("author") : "");
      meta.config_toml = config_toml;
      meta.seed = cfg.system.seed;
      meta.parameters = {{"version", std::string(kVersion) + " (" + kGitDescribe + ")"}};
      meta.angular_velocity = cfg.system.rough();
      meta.dimension = cfg.system.dimension;
      meta.diameter = grain_diameter;  // mixtures: per-grain datasets (empty otherwise)
      meta.mass = grain_mass;
      meta.species = grain_species;
      h5.emplace(dir / "trajectory.h5", particle_count, meta);
    }
  }

  // --- the stage loop -------------------------------------------------------------------------

  const io::StageConfig& stage_cfg() const { return cfg.stages[ds.stage]; }

  // The engine for `rule` (and the grain model of the configuration, with the current stage's
  // beta) from a state or an engine image.
  // A state given as an rvalue is given up (the engine releases it as it copies it).
  template <class From>
  void make_engine(From&& from, const AnyRule& rule) {
    std::visit(
        [&](const auto& r) {
          using R = std::decay_t<decltype(r)>;
          if (cfg.system.dimension == 2) {
            engine.emplace(std::in_place_type<DiskEngine<R>>, from, r, SmoothDisks{},
                           engine_options);
          } else if (cfg.system.rough()) {
            engine.emplace(std::in_place_type<RoughEngine<R>>, from, r,
                           io::stage_rough_model(cfg.system, stage_cfg()), engine_options);
          } else if (cfg.system.mixture()) {
            engine.emplace(std::in_place_type<MixtureEngine<R>>, from, r, Mixture{},
                           engine_options);
          } else if (shells) {
            engine.emplace(std::in_place_type<ShellEngine<R>>, from, r, SmoothSpheres{},
                           engine_options);
          } else {
            engine.emplace(std::in_place_type<EventEngine<R>>, std::forward<From>(from), r,
                           engine_options);
          }
        },
        rule);
  }

  std::uint64_t engine_events() {
    if (!engine) return 0;
    return with_engine(engine, [](auto& e) { return e.stats().events; });
  }

  void begin_stage() {
    // Stage 0 starts from `initial`, which nothing needs afterwards: moved, not copied (10^6
    // grains: 60 MB less for the whole run). Put back if the engine cannot be built, so that a
    // second attempt (the Python interface) starts from the same state.
    // Later stages start from the previous stage's engine, which gives its memory back while
    // its state is built (release_state: the state never sits beside the whole engine), and
    // the state is given up to the new engine (released as it is copied): a stage change costs
    // little more than one engine. If the new engine cannot be built, the state is kept in
    // `initial` as for stage 0.
    const bool from_initial = !engine;
    SystemState s;
    if (from_initial) {
      s = std::move(initial);
    } else {
      ds.events_before += engine_events();
      s = with_engine(engine, [](auto& e) { return give_up_state(e); });
      engine.reset();
    }
    initial = SystemState{};
    const io::StageConfig& sc = stage_cfg();
    const int d = cfg.system.dimension;
    // Mixtures: mass-weighted, sum m_i |V_i|^2 / (3 (N - 1)).
    const double T = cfg.system.mixture() ? mixture_temperature(s) : profile_temperature(s, d);
    double a = sc.shear_rate.value;
    AnyRule rule;
    try {
      const double density = static_cast<double>(s.size()) / (d == 2 ? s.L * s.L : s.L * s.L * s.L);
      if (sc.shear_rate.energy_balance) {
        a = theory::energy_balance_shear_rate(density, T, sc.alpha, d);
        if (!std::isfinite(a)) {
          throw std::runtime_error(
              "stage '" + sc.name +
              "': the energy-balance shear rate is not finite at T = " + std::to_string(T));
        }
      }
      set_shear_rate(s, a);
      rule = io::stage_rule(sc);
      make_engine(std::move(s), rule);
    } catch (...) {
      if (!engine) initial = std::move(s);
      throw;
    }
    ds.alpha = sc.alpha;
    ds.tc = sc.tc;
    ds.shear_rate = a;
    ds.rule_kind = static_cast<std::int32_t>(rule.index());
    ds.stage_start_collisions = s.collisions;
    ds.stage_start_time = s.time;
    ds.stage_start_temperature = T;
    const double s_time = s.time, s_L = s.L;
    const std::size_t s_size = particle_count;
    s = SystemState{};  // the engine holds the state now
    ds.window_start = with_engine(engine, [](auto& e) { return e.accumulators(); });
    ds.last_temperature = T;
    ds.stage_begun = 1;
    sample();  // the stage's starting point (windowed quantities are NaN: empty window)
    if (cfg.output.every_time) {
      // Time samples continue from the stage's start (sampled just above).
      const auto k = static_cast<std::uint64_t>(std::floor(s_time / *cfg.output.every_time));
      ds.next_time_sample = std::max(ds.next_time_sample, k + 1);
    }
    if (!opt.quiet) {
      fmt::print(stderr,
                 "[{}] alpha = {:g}{}, shear rate a = {:.6g}{}, T = {:.6g}, N = {}, L = {:.6g}\n",
                 sc.name, sc.alpha, rule_note(rule), a,
                 sc.shear_rate.energy_balance ? " (energy balance)" : "", T, s_size, s_L);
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
        fmt::print(stderr, "[{}] no further collisions can happen; ending the stage\n", sc.name);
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
      update_status_if_due();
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
    record_stage_order(stage_orders, ds.stage, engine_collisions(), particle_count, pieces());
    release_snapshot();
    checkpoint();
    write_summary();
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    progress.finish_stage(c, ds.last_temperature, cpu_seconds() - stage_cpu_start);
    print_stage_warnings(dir, ds.stage);  // not steady, not melted
  }

  // --- inelastic collapse (collapse_detector.hpp) --------------------------------------------
  // Observation only: a snapshot into the scratch and the grains' collision counters.

  double current_temperature() {
    const double T = observables::kinetic_temperature(pieces(), cfg.system.dimension).T;
    release_snapshot();
    return T;
  }

  void start_collapse_window() {
    if (ds.alpha >= 1.0) return;  // elastic collisions cannot collapse
    if (!collapse) {
      const bool disks = cfg.system.dimension == 2;
      collapse.emplace(particle_count, particle_count / (disks ? box * box : box * box * box),
                       cfg.system.dimension);
    }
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
      where += ", " + (dir / "snapshots" / snapshot_name(r->collisions)).string();
    }
    where += "); status.json says \"failed\".";
    throw CollapseError(*r, collapse_message(*r, stage_cfg().name, ds.stage, ds.tc, where));
  }

  // --- outputs --------------------------------------------------------------------------------

  void take_snapshot() {
    with_engine(engine, [&](auto& e) { e.snapshot(snap); });
  }
  // The scratch is given back after each use: held between uses it would add its 60 B a grain
  // to every moment of the run, the engine's rebuilds and the next stage's engine included.
  void release_snapshot() { snap = Snapshot{}; }

  // The engine's snapshot in pieces of kSnapshotRows grains, each made in the scratch when it is
  // needed (EventEngine::snapshot_rows): the outputs and observables read it so, the same values
  // as from the whole snapshot, which at 10^6 grains would add 60 MB to the engine. The engines
  // behind walled_engine.hpp give the whole snapshot, taken once, as one piece. Call
  // release_snapshot() after use.
  static constexpr std::size_t kSnapshotRows = 16384;
  SnapshotPieces pieces() {
    const bool piecewise =
        with_engine(engine, [](auto& e) { return SnapshotInRows<std::decay_t<decltype(e)>>; });
    if (!piecewise) {
      take_snapshot();
      return one_piece(snap);
    }
    return [this](SnapshotVisitor f) {
      with_engine(engine, [&](auto& e) {
        if constexpr (SnapshotInRows<std::decay_t<decltype(e)>>) {
          const std::size_t n = e.size();
          for (std::size_t b = 0; b < n; b += kSnapshotRows) {
            e.snapshot_rows(b, std::min(n, b + kSnapshotRows), snap);
            f(snap);
          }
        }
      });
    };
  }

  std::uint64_t engine_collisions() {
    return with_engine(engine, [](auto& e) { return e.collisions(); });
  }

  void sample() {
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    const double t = with_engine(engine, [](auto& e) { return e.time(); });
    if (c == ds.last_sample_collisions && t == ds.last_sample_time &&
        ds.stage == ds.last_sample_stage) {
      return;
    }
    const Accumulators now = with_engine(engine, [](auto& e) { return e.accumulators(); });
    const Accumulators window = now - ds.window_start;
    const std::uint64_t events = ds.events_before + engine_events();
    sampler->measure(pieces(), window, SampleContext{ds.stage, ds.alpha, events, stage_beta()});
    release_snapshot();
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
      if (p->axis == 2 && cfg.system.dimension == 2) continue;  // disks: no z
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
      if (cfg.system.rough()) h5->append_observable("T_rot", c, t, vals[find("T_rot")]);
      for (std::size_t k = 0; k < names.size(); ++k) {  // mixtures: the species temperatures
        if (names[k].rfind("T_S", 0) == 0) h5->append_observable(names[k], c, t, vals[k]);
      }
      const std::size_t it = find("Txx"), ip = find("Pxx"), im = find("px");
      if (cfg.system.dimension == 2) {
        // Disks: the 2 x 2 tensors (xx, yy, xy) and (px, py); the z components are exactly 0.
        const double tt[3] = {vals[it], vals[it + 1], vals[it + 3]};
        const double pt[3] = {vals[ip], vals[ip + 1], vals[ip + 3]};
        h5->append_observable("temperature_tensor", c, t, std::span<const double>(tt, 3));
        h5->append_observable("pressure_tensor", c, t, std::span<const double>(pt, 3));
        h5->append_observable("momentum", c, t, std::span<const double>(&vals[im], 2));
      } else {
        h5->append_observable("temperature_tensor", c, t, std::span<const double>(&vals[it], 6));
        h5->append_observable("pressure_tensor", c, t, std::span<const double>(&vals[ip], 6));
        h5->append_observable("momentum", c, t, std::span<const double>(&vals[im], 3));
      }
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
      for (int f = 0; f < observables::kNumModeFields; ++f) {
        const observables::ModeAmplitude& a = sampler->mode_y().field[f];
        const double re_im[2] = {a.re(), a.im()};
        h5->append_observable(
            std::string("mode_") +
                observables::mode_field_name(static_cast<observables::ModeField>(f)) + "_y_m1",
            c, t, std::span<const double>(re_im, 2));
      }
      for (const observables::Profile* p : {&sampler->profile_y(), &sampler->profile_z()}) {
        if (p->axis == 2 && cfg.system.dimension == 2) continue;  // disks: no z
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
    const std::string name = snapshot_name(c);
    io::XyzInfo info = {{"Stage", stage_cfg().name},
                        {"Alpha", io::format_g17(ds.alpha)},
                        {"Seed", std::to_string(cfg.system.seed)},
                        {"Version", kVersion}};
    io::XyzOptions xyz_options;
    xyz_options.dimension = cfg.system.dimension;
    io::write_xyz(dir / "snapshots" / name, particle_count, pieces(), info, xyz_options);
    release_snapshot();
    ds.last_snapshot_collisions = c;
    ++ds.snapshots;
  }

  void frame() {
    if (!h5) return;
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    if (c == ds.last_frame_collisions) return;
    h5->append_frame(pieces(), {ds.stage, ds.alpha});
    release_snapshot();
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
    // Streamed into checkpoint.bin.tmp section by section (io::CheckpointWriter): the file is
    // never held in memory, nor is the engine's state copied whole (engine_checkpoint.hpp).
    io::CheckpointWriter w(dir / "checkpoint.bin");
    w.put("config", config_toml);
    w.put("driver", ds);
    w.put("stage_orders", serialize_stage_orders(stage_orders));
    if (h5) {
      w.put("h5md_counts", h5->counts().serialize());
      // Its size now (after the fsync): a resume refuses a shorter file as damaged and tells
      // it from one cut off by a later failed write (H5mdWriter::resume).
      const std::uint64_t bytes = fs::file_size(h5->path());
      w.put("h5md_bytes", bytes);
    }
    with_engine(engine, [&](auto& e) {
      put_engine_image(w, e.size(), [&e](std::size_t begin, std::size_t end, unsigned parts) {
        return e.image(begin, end, parts);
      });
      put_rule(w, AnyRule(e.rule()));
    });
    w.finish();
    // The new checkpoint is in checkpoint.bin.tmp; the one it replaces becomes
    // checkpoint.prev.bin before the rename (commit: fsync, rename, fsync the directory), so
    // that at every moment checkpoint.bin is complete and the previous one is kept in case the
    // newest is found damaged (resume).
    keep_previous_checkpoint();
    w.commit();
    ds.last_checkpoint_collisions = c;
    checkpoint_info = checkpoint_json("checkpoint.bin");
    write_status("running");
  }

  // Where the engine stands, as status.json's "checkpoint" and "resumed_from" record it.
  nlohmann::ordered_json checkpoint_json(const std::string& file) {
    nlohmann::ordered_json j;
    j["file"] = file;
    j["stage"] = ds.stage;
    j["stage_name"] = ds.stage < static_cast<std::int32_t>(cfg.stages.size())
                          ? cfg.stages[ds.stage].name
                          : std::string();
    j["collisions"] = with_engine(engine, [](auto& e) { return e.collisions(); });
    j["time"] = with_engine(engine, [](auto& e) { return e.time(); });
    return j;
  }

  // checkpoint.bin -> checkpoint.prev.bin, atomically (a hard link renamed over the old previous
  // one; a copy where the file system has no hard links).
  void keep_previous_checkpoint() {
    const fs::path cur = dir / "checkpoint.bin", prev = dir / "checkpoint.prev.bin";
    if (!fs::is_regular_file(cur)) return;
    install_copy(cur, prev, false);  // the commit that follows fsyncs the directory
  }

  // Make `to` (atomically) a file with the content of `from`.
  static void install_copy(const fs::path& from, const fs::path& to, bool sync_directory = true) {
    const fs::path tmp = io::temporary_path_for(to);
    std::error_code ec;
    fs::remove(tmp, ec);
    // Already the same file (a hard link made before): rename would do nothing.
    if (fs::exists(to, ec) && fs::equivalent(from, to, ec)) return;
    fs::create_hard_link(from, tmp, ec);
    if (ec) {
      if (!fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec) || ec) {
        throw io::IoError("cannot copy " + from.string() + " to " + tmp.string() + ": " +
                          ec.message());
      }
      io::fsync_file(tmp);
    }
    fs::rename(tmp, to, ec);
    if (ec) {
      throw io::IoError("cannot rename " + tmp.string() + " to " + to.string() + ": " +
                        ec.message());
    }
    if (sync_directory) io::fsync_directory(to.parent_path());
  }

  // status.json: what a workflow (reproduce, sweeps) checks to know a run is complete, and
  // what tells a live run from a dead one (docs/output-formats.md, "status.json").
  void write_status(const std::string& state, const std::string& message = "") {
    nlohmann::ordered_json j;
    j["state"] = state;  // running, interrupted, failed, finished
    j["engine"] = engine_name();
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
    j["stage_name"] = ds.stage < static_cast<std::int32_t>(cfg.stages.size())
                          ? cfg.stages[ds.stage].name
                          : std::string();
    j["T"] = ds.last_temperature;  // at the last sample (null before the first)
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - rate_clock).count();
    if (rate_clock == std::chrono::steady_clock::time_point{} || c < rate_collisions) {
      rate_clock = now;
      rate_collisions = c;
    } else if (wall >= 0.5) {
      status_rate = static_cast<double>(c - rate_collisions) / wall;
      rate_clock = now;
      rate_collisions = c;
    }
    j["collisions_per_second"] = status_rate;
    const double peak = peak_resident_bytes();
    j["peak_resident_bytes"] = peak;
    j["peak_resident_bytes_per_particle"] =
        particle_count > 0 ? peak / static_cast<double>(particle_count) : kNaN;
    if (!checkpoint_info.empty()) j["checkpoint"] = checkpoint_info;
    if (!resumed_from.empty()) j["resumed_from"] = resumed_from;
    j["host"] = host_name();
    j["pid"] = static_cast<long>(getpid());
    j["started"] = iso_utc(started_unix);
    const double unix_now = unix_time_now();
    j["last_update"] = iso_utc(unix_now);
    j["last_update_unix"] = std::floor(unix_now * 1000) / 1000;
    j["update_every_seconds"] = opt.status_every_seconds;
    if (!opt.command_line.empty()) j["command"] = opt.command_line;
    if (!started_with.empty()) j["started_with"] = started_with;
    if (!message.empty()) j["message"] = message;
    io::write_json_atomic(dir / "status.json", j);
    status_clock = now;
    status_running = state == "running";
  }

  // Between chunks of a stage: status.json again once opt.status_every_seconds have passed.
  void update_status_if_due() {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - status_clock).count() >=
        opt.status_every_seconds) {
      write_status("running");
    }
  }

  void write_summary() {
    flush_outputs();
    if (grain_diameter.empty()) {
      write_summary_json(dir, cfg, particle_count, box, stage_orders, nullptr, engine_name());
    } else {
      const MixtureGrainsInfo g{grain_diameter, grain_mass, grain_species};
      write_summary_json(dir, cfg, particle_count, box, stage_orders, &g, engine_name());
    }
  }

  // --- resume ---------------------------------------------------------------------------------

  // A checkpoint read and checked, nothing else touched yet.
  struct LoadedCheckpoint {
    fs::path path;
    std::optional<io::CheckpointReader> reader;
    DriverState ds;
    EngineImagePieces img;        // read from the file a piece at a time when the engine is built
    std::string fallback_reason;  // set when this is the previous checkpoint, used instead
    std::vector<StageOrder> stage_orders;
  };

  // Refused whichever checkpoint it is: the run directory was changed, not damaged.
  class OtherConfiguration : public SetupError {
   public:
    using SetupError::SetupError;
  };

  LoadedCheckpoint read_checkpoint(const fs::path& path) const {
    LoadedCheckpoint lc;
    lc.path = path;
    lc.reader.emplace(path);
    const io::CheckpointReader& r = *lc.reader;
    if (r.get_string("config") != config_toml) {
      throw OtherConfiguration("checkpoint " + path.string() +
                               ": it was written for another configuration than " +
                               (dir / "config.toml").string());
    }
    lc.ds = r.get<DriverState>("driver");
    if (lc.ds.format != kDriverFormat) {
      throw SetupError("checkpoint " + path.string() + ": driver format " +
                       std::to_string(lc.ds.format) + ", this build reads " +
                       std::to_string(kDriverFormat));
    }
    if (lc.ds.stage < 0 || lc.ds.stage >= static_cast<std::int32_t>(cfg.stages.size())) {
      throw SetupError("checkpoint " + path.string() + ": stage " + std::to_string(lc.ds.stage) +
                       " does not exist (the configuration has " +
                       std::to_string(cfg.stages.size()) + ")");
    }
    if (r.has("stage_orders")) lc.stage_orders = parse_stage_orders(r.get_string("stage_orders"));
    try {
      lc.img = get_engine_image_pieces(r, "checkpoint " + path.string());
    } catch (const std::runtime_error& err) {
      throw SetupError(err.what());
    }
    return lc;
  }

  // The newest checkpoint, or the previous one when the newest is damaged or missing (a
  // configuration mismatch is refused whichever it is). Throws the newest one's problem when
  // neither can be used.
  LoadedCheckpoint choose_checkpoint() const {
    const fs::path newest = dir / "checkpoint.bin", prev = dir / "checkpoint.prev.bin";
    const bool have_prev = fs::exists(prev);
    std::string problem;
    if (fs::exists(newest) || !have_prev) {
      try {
        return read_checkpoint(newest);
      } catch (const OtherConfiguration&) {
        throw;
      } catch (const std::exception& e) {
        if (!have_prev) throw;
        problem = e.what();
      }
    } else {
      problem = "no " + newest.string();
    }
    try {
      LoadedCheckpoint lc = read_checkpoint(prev);
      lc.fallback_reason = problem;
      return lc;
    } catch (const std::exception& e) {
      throw SetupError(problem + "; the previous checkpoint cannot be used either: " + e.what());
    }
  }

  // The engine and driver state of a checkpoint (no file is touched).
  void restore_engine(const LoadedCheckpoint& lc) {
    ds = lc.ds;
    stage_orders = lc.stage_orders;
    const EngineImagePieces& img = lc.img;
    particle_count = img.n;
    box = img.head.le.L;
    grain_diameter = img.head.diameter;  // mixtures (by original id; empty otherwise)
    grain_mass = img.head.mass;
    grain_species = img.head.species;
    // The engine that wrote the checkpoint continues it (the other would not be the run that
    // never stopped): "auto" follows it, "on" or "off" must agree with it.
    shells = image_has_shells(img.head);
    const std::string& v = cfg.engine.neighbour_shells;
    if ((v == "on" && !shells) || (v == "off" && shells)) {
      throw SetupError("checkpoint " + lc.path.string() + " was written by the " +
                       (shells ? "neighbour-shell" : "cell") +
                       " engine, but engine.neighbour_shells = '" + v +
                       "' asks for the other; a run continues with the engine it was "
                       "started with (set engine.neighbour_shells = 'auto' or '" +
                       (shells ? "on" : "off") + "')");
    }
    AnyRule rule;
    if (lc.reader->has("rule")) {
      try {
        rule = get_rule(*lc.reader, "checkpoint " + lc.path.string());
      } catch (const std::runtime_error& err) {
        throw SetupError(err.what());
      }
    } else if (ds.rule_kind == 0 || ds.rule_kind == 1) {  // written before the rule registry
      rule =
          ds.rule_kind == 1 ? AnyRule(TCModel{ds.alpha, ds.tc}) : AnyRule(ConstantAlpha{ds.alpha});
    } else {
      throw SetupError("checkpoint " + lc.path.string() + ": no 'rule' section and rule_kind " +
                       std::to_string(ds.rule_kind) +
                       " (only 0, constant alpha, and 1, TC model, were written without one)");
    }
    try {
      make_engine(img, rule);
    } catch (const std::invalid_argument& err) {  // an image the engine cannot continue
      throw SetupError("checkpoint " + lc.path.string() + ": " + err.what());
    }
  }

  // Cut every output back to what it held at the checkpoint, then append.
  void rewind_outputs(const LoadedCheckpoint& lc) {
    const io::CheckpointReader& r = *lc.reader;
    const std::size_t n = particle_count;
    timeseries.emplace(io::CsvWriter::resume(dir / "timeseries.csv", new_sampler()->columns(),
                                             ds.timeseries_rows));
    profiles.emplace(
        io::CsvWriter::resume(dir / "profiles.csv", profile_columns(), ds.profile_rows));
    if (cfg.output.h5md) {
      // Copy what the checkpoint expects into a fresh file (robust even after SIGKILL).
      const std::uint64_t bytes = r.has("h5md_bytes") ? r.get<std::uint64_t>("h5md_bytes") : 0;
      h5.emplace(io::H5mdWriter::resume(dir / "trajectory.h5", n,
                                        io::H5mdCounts::parse(r.get_string("h5md_counts")), bytes));
    }
  }

  // After resuming from checkpoint.prev.bin: keep the damaged newest as checkpoint.damaged.bin
  // and put a copy of the previous one in its place, so that checkpoint.bin is a good checkpoint
  // again (and the next checkpoint does not rotate the damaged file into checkpoint.prev.bin).
  void replace_damaged_checkpoint() {
    const fs::path cur = dir / "checkpoint.bin", damaged = dir / "checkpoint.damaged.bin";
    std::error_code ec;
    if (fs::exists(cur)) {
      fs::remove_all(damaged, ec);
      fs::rename(cur, damaged, ec);
      if (ec) {
        throw io::IoError("cannot rename " + cur.string() + " to " + damaged.string() + ": " +
                          ec.message());
      }
    }
    install_copy(dir / "checkpoint.prev.bin", cur);
  }

  static std::string format_number(double x) { return fmt::format("{:.6g}", x); }

  // "stage 'production' (2 of 2) at 250000 collisions, t = 61.2"
  std::string position() {
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    const double t = with_engine(engine, [](auto& e) { return e.time(); });
    return "stage '" + stage_cfg().name + "' (" + std::to_string(ds.stage + 1) + " of " +
           std::to_string(cfg.stages.size()) + ") at " + std::to_string(c) +
           " collisions, t = " + format_number(t);
  }

  // What status.json said before this process (empty if unreadable).
  nlohmann::ordered_json previous_status() const {
    try {
      return io::read_json(dir / "status.json");
    } catch (const std::exception&) {
      return {};
    }
  }

  // The command that started the run, from the status.json found by a resume.
  static std::string original_command(const nlohmann::ordered_json& before) {
    for (const char* key : {"started_with", "command"}) {
      if (before.is_object() && before.contains(key) && before[key].is_string()) {
        return before[key].get<std::string>();
      }
    }
    return "";
  }

  void load_checkpoint() {
    const nlohmann::ordered_json before = previous_status();
    const std::string before_state =
        before.is_object() && before.contains("state") && before["state"].is_string()
            ? before["state"].get<std::string>()
            : "";
    started_with = original_command(before);
    LoadedCheckpoint lc = choose_checkpoint();
    restore_engine(lc);
    lc.img = EngineImagePieces{};  // the engine holds it now
    const std::string file = lc.path.filename().string();
    checkpoint_info = checkpoint_json(file);
    resumed_from = checkpoint_info;
    if (!lc.fallback_reason.empty()) resumed_from["newest_unusable"] = lc.fallback_reason;
    const std::uint64_t c = with_engine(engine, [](auto& e) { return e.collisions(); });
    const double t = with_engine(engine, [](auto& e) { return e.time(); });
    const bool complete = ds.stage + 1 == static_cast<std::int32_t>(cfg.stages.size()) &&
                          ds.stage_begun && stage_done(c, t);
    if (complete && before_state == "finished" && lc.fallback_reason.empty()) {
      already_complete = true;  // nothing to do, nothing touched
      return;
    }
    rewind_outputs(lc);
    if (!lc.fallback_reason.empty()) {
      replace_damaged_checkpoint();
      checkpoint_info["file"] = "checkpoint.bin";
      fmt::print(
          stderr,
          "granshear run: warning: {}; resuming from the previous checkpoint {} "
          "instead ({}): the work since then is done again{}\n",
          lc.fallback_reason, lc.path.string(), position(),
          fs::exists(dir / "checkpoint.damaged.bin")
              ? ", and the damaged file is kept as " + (dir / "checkpoint.damaged.bin").string()
              : std::string());
    } else if (!opt.quiet) {
      fmt::print(stderr, "granshear run: resuming {} from {}: {}\n", dir.string(), lc.path.string(),
                 position());
    }
    // Only the end of run() is left if the last stage was ended (end_stage() recorded its order
    // and wrote the checkpoint). A periodic checkpoint on the stage's final collision comes
    // before end_stage(): then the stage is ended here as in the run that never stopped.
    const bool ended = std::any_of(stage_orders.begin(), stage_orders.end(), [&](const auto& o) {
      return o.stage == static_cast<std::size_t>(ds.stage);
    });
    finalize_only = complete && ended && before_state != "failed";
  }

  // --- top level ------------------------------------------------------------------------------

  int run() {
    if (already_complete) {
      fmt::print(stderr,
                 "granshear run: the run in {} is complete ({}, the end of its last "
                 "stage; status.json says finished): nothing to do\n",
                 dir.string(), position());
      return 0;
    }
    StopSignalGuard guard;
    stop_flag() = 0;
    if (!status_running) write_status("running");
    if (finalize_only) {
      // Killed after the last stage's checkpoint, before status "finished": only the end of
      // run() is left to do.
      write_summary();
      sync_outputs();
      write_status("finished");
      fmt::print(stderr,
                 "granshear run: the run in {} had ended ({}) without saying so: "
                 "summary.json and status.json written\n",
                 dir.string(), position());
      return 0;
    }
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
            fmt::print(stderr,
                       "\nstopped by signal {}: checkpoint written to {}; continue with "
                       "granshear run --resume {}\n",
                       sig, (dir / "checkpoint.bin").string(), dir.string());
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
      if (rate->energy_balance && cfg.system.mixture()) {
        throw io::ConfigError("shear_rate",
                              "shear_rate = 'energy-balance' is not allowed with system.model = '" +
                                  cfg.system.model +
                                  "': the theory's energy balance is that of identical spheres; "
                                  "give a number");
      }
      if (rate->energy_balance) {
        const int d = cfg.system.dimension;
        const double density =
            static_cast<double>(s.size()) / (d == 2 ? s.L * s.L : s.L * s.L * s.L);
        a = theory::energy_balance_shear_rate(density, profile_temperature(s, d), new_alpha, d);
      }
      if (!std::isfinite(a)) {
        throw io::ConfigError("shear_rate", "shear_rate = " + std::to_string(a) +
                                                " is not allowed: must be a finite number");
      }
      if (a != 0 && s.shear_rate == 0 && s.strain == 0) {
        // The cell grid of an unsheared start may be too small for sheared cell widths.
        ShearedCellGrid probe;
        try {
          probe.init(s.L, true, largest_diameter(), 1);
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
    AnyRule rule = with_engine(engine, [](auto& e) { return AnyRule(e.rule()); });
    if (alpha || tc) {
      if (std::holds_alternative<VelocityDependentAlpha>(rule)) {
        throw io::ConfigError("alpha",
                              "alpha and tc cannot be changed while the stage's rule is "
                              "velocity-dependent: start a stage with the rule you want instead");
      }
      rule = new_tc > 0 ? AnyRule(TCModel{new_alpha, new_tc}) : AnyRule(ConstantAlpha{new_alpha});
    }
    ds.rule_kind = static_cast<std::int32_t>(rule.index());
    make_engine(s, rule);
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
    const SnapshotPieces each = pieces();
    const Accumulators now = with_engine(engine, [](auto& e) { return e.accumulators(); });
    if (observe_stage != ds.stage || observe_events_before != ds.events_before) {
      observe_start = now;  // a new engine since the last call: the window starts now
    }
    if (!observe_sampler) observe_sampler = new_sampler();
    const Accumulators window = now - observe_start;
    observe_sampler->measure(
        each, window,
        SampleContext{ds.stage, ds.alpha, ds.events_before + engine_events(), stage_beta()});
    release_snapshot();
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
  give_back_large_blocks();
  auto impl = std::make_unique<Impl>();
  impl->cfg = std::move(config);
  impl->opt = options;
  impl->dir = options.out_dir;
  impl->build_initial_state();
  impl->choose_engine();
  // The command line (with its output path) goes to status.json, not config.toml, so that two
  // runs of the same configuration have identical outputs wherever they are written. [meta]
  // engine records the engine engine.neighbour_shells chose (informational, like all of [meta]).
  impl->config_toml = io::to_toml(impl->cfg, {{"engine", impl->engine_name()}});
  impl->set_engine_options();
  impl->make_sampler();
  impl->prepare_directory();
  impl->open_outputs_fresh();
  return Simulation(std::move(impl));
}

Simulation Simulation::resume(const RunOptions& options,
                              const std::optional<io::RunConfig>& expected) {
  give_back_large_blocks();
  auto impl = std::make_unique<Impl>();
  impl->opt = options;
  impl->dir = options.out_dir;
  const fs::path& dir = impl->dir;
  const fs::path cfg_path = dir / "config.toml";
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    throw SetupError("cannot resume: the directory '" + dir.string() +
                     "' does not exist (give the output directory of a granshear run)");
  }
  if (!fs::is_directory(dir, ec)) {
    throw SetupError("cannot resume: '" + dir.string() +
                     "' is not a directory (give the output directory of a granshear run)");
  }
  const auto have_checkpoint = [&] {
    return fs::exists(dir / "checkpoint.bin") || fs::exists(dir / "checkpoint.prev.bin");
  };
  if (!have_checkpoint() && !fs::exists(cfg_path)) {
    throw SetupError("cannot resume: no checkpoint.bin and no config.toml in '" + dir.string() +
                     "' (not the output directory of a granshear run)");
  }
  // One writer: nothing below is written before the lock is held.
  impl->lock = RunLock::acquire(dir, options.command_line);
  impl->note_lock_takeover();
  impl->config_toml = io::read_file(cfg_path);
  if (impl->config_toml.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw SetupError("cannot resume '" + dir.string() + "': " + cfg_path.string() +
                     " is empty (it should hold the configuration the run was started with)");
  }
  impl->cfg = io::parse_config(impl->config_toml, {}, cfg_path.string(), dir);
  if (expected && !(*expected == impl->cfg)) {
    throw SetupError("cannot resume '" + dir.string() +
                     "': the configuration given differs from the one the run was started with (" +
                     cfg_path.string() + ")");
  }
  impl->set_engine_options();
  if (!have_checkpoint()) {
    // Stopped (e.g. killed) before its first checkpoint: there is nothing to continue, and a run
    // is a pure function of its configuration, so it starts again in place from config.toml.
    impl->started_with = Impl::original_command(impl->previous_status());
    impl->build_initial_state();
    impl->choose_engine();
    impl->make_sampler();
    fs::create_directories(dir / "snapshots", ec);
    if (!options.quiet) {
      fmt::print(stderr,
                 "granshear run: {} has no checkpoint yet (stopped before the first one): "
                 "starting the run again in place from {}\n",
                 dir.string(), cfg_path.string());
    }
    impl->open_outputs_fresh();
    return Simulation(std::move(impl));
  }
  impl->load_checkpoint();
  impl->make_sampler();
  return Simulation(std::move(impl));
}

}  // namespace granshear::simulation
