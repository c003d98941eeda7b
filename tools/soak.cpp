// granshear_soak: a very long run of the sheared study system with periodic invariant checks
// (issue 8; driven by scripts/soak.sh, not part of CI).
//
//   granshear_soak --out DIR [--collisions 1e9] [--segment 1e7] [--N 13500] [--density 0.25]
//                  [--alpha 0.7] [--melt 5e6] [--seed 1] [--restart-every 10] [--resume]
//
// The system of the study: N spheres on an FCC lattice at density n, Maxwell velocities at T = 1,
// melted elastically, then sheared at the energy-balance rate a(n, T, alpha) of the theory module
// with restitution alpha (EventEngine<ConstantAlpha>, the engine the driver runs). It runs in
// segments; after every segment, on the synchronized state:
//   - overlaps: every pair (cell search with the Lees-Edwards minimum image, cross-checked
//     against the O(N^2) search at the first check): the smallest gap d - sigma must be above
//     -kOverlapTolerance;
//   - momentum: the sum of peculiar velocities (conserved under Lees-Edwards shear; it starts at
//     zero) must stay below kMomentumTolerance * sqrt(N T). Round-off makes it grow slowly
//     (~1e-12 after 1e6 collisions of N = 500); one wrong collision would give ~N^-1/2;
//   - exact energy bookkeeping: E = sum |V|^2 / 2 changes by -a (K_xy + W_xy) - loss, K the time
//     integral of sum V_x V_y, W the collisional virial and loss the dissipated energy (all
//     three kept by the engine's accumulators): per segment and cumulatively from the start of
//     shear, the relative mismatch must stay below kEnergyTolerance;
//   - the clock advances, T stays finite and positive.
// Every --restart-every segments the engine is rebuilt from its EngineImage (as a resumed run
// is), and DIR/soak_state.bin (a checkpoint container, written atomically) lets a killed soak
// continue with --resume. Each segment prints one line; DIR/soak.json holds the figures
// (updated after every segment). Exit 0 when every check passed, 1 on the first violation.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/event_engine.hpp"
#include "engine/initial_state.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/json.hpp"
#include "rules/constant_alpha.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "simulation/state_check.hpp"
#include "theory/uniform_shear.hpp"

namespace fs = std::filesystem;
using namespace granshear;

namespace {

constexpr double kOverlapTolerance = 1e-10;  // positions O(L) ~ 40 resolve contact to ~1e-13
constexpr double kMomentumTolerance = 1e-6;  // |sum V| / sqrt(N T); one bad collision ~ N^-1/2
constexpr double kEnergyTolerance = 1e-9;    // |dE - (work - loss)| / max(|work|, loss)
constexpr std::uint32_t kSoakFormat = 2;     // 2: the run driver's engine-image layout

using Engine = EventEngine<ConstantAlpha>;

struct Options {
  fs::path out;
  double collisions = 1e9, segment = 1e7, melt = 5e6;
  std::int64_t N = 13500;
  double density = 0.25, alpha = 0.7;
  std::uint64_t seed = 1;
  int restart_every = 10;
  bool resume = false;
};

// The soak's own running figures (a checkpoint section).
struct Figures {
  std::uint32_t format = kSoakFormat;
  std::uint32_t pad = 0;
  double shear_rate = 0;
  std::uint64_t start_collisions = 0;  // at the start of shear
  double start_time = 0;
  double start_energy = 0;
  Accumulators start_acc;
  std::uint64_t segments = 0, overlap_checks = 0, pair_checks = 0, restarts = 0, resumes = 0;
  double min_gap = std::numeric_limits<double>::infinity();
  double max_momentum = 0;  // max |sum V| / sqrt(N T)
  double max_energy_error_segment = 0, max_energy_error_total = 0;
  double T_min = std::numeric_limits<double>::infinity(), T_max = 0, T_sum = 0;
  double wall_seconds = 0, cpu_seconds = 0;
};

double cpu_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
         1e-6 * u.ru_stime.tv_usec;
}

double energy(const SystemState& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 V{s.v[i].x - s.shear_rate * s.r[i].y, s.v[i].y, s.v[i].z};
    e += 0.5 * (V.x * V.x + V.y * V.y + V.z * V.z);
  }
  return e;
}

Vec3 momentum(const SystemState& s) {
  Vec3 p;
  for (std::size_t i = 0; i < s.size(); ++i) {
    p += Vec3{s.v[i].x - s.shear_rate * s.r[i].y, s.v[i].y, s.v[i].z};
  }
  return p;
}

void save(const fs::path& path, const Engine& e, const Figures& f) {
  const EngineImage img = e.image();
  io::CheckpointBuilder b;
  b.put("soak", f);
  simulation::put_engine_image(b, img);
  b.write(path);
}

Engine load(const fs::path& path, Figures& f, double alpha) {
  const io::CheckpointReader r(path);
  f = r.get<Figures>("soak");
  if (f.format != kSoakFormat) throw std::runtime_error(path.string() + ": other soak format");
  const EngineImage img = simulation::get_engine_image(r, path.string());
  return Engine(img, ConstantAlpha{alpha});
}

nlohmann::ordered_json report(const Options& o, const Figures& f, const Engine& e, bool ok,
                              const std::string& failure) {
  nlohmann::ordered_json j;
  j["ok"] = ok;
  if (!failure.empty()) j["failure"] = failure;
  j["N"] = o.N;
  j["density"] = o.density;
  j["alpha"] = o.alpha;
  j["shear_rate"] = f.shear_rate;
  j["seed"] = o.seed;
  j["collisions_sheared"] = e.collisions() - f.start_collisions;
  j["collisions_total"] = e.collisions();
  j["events"] = e.stats().events;
  j["time_sheared"] = e.time() - f.start_time;
  j["strain_sheared"] = f.shear_rate * (e.time() - f.start_time);
  j["collisions_per_sphere"] =
      static_cast<double>(e.collisions() - f.start_collisions) / static_cast<double>(o.N);
  j["segments"] = f.segments;
  j["segment_collisions"] = o.segment;
  j["overlap_checks"] = f.overlap_checks;
  j["pair_distances_checked"] = f.pair_checks;
  j["min_gap"] = f.min_gap;  // min over checks of (d - sigma)
  j["max_momentum_over_sqrt_NT"] = f.max_momentum;
  j["max_energy_error_segment"] = f.max_energy_error_segment;
  j["max_energy_error_cumulative"] = f.max_energy_error_total;
  j["T_min"] = f.T_min;
  j["T_max"] = f.T_max;
  j["T_mean"] = f.segments ? f.T_sum / static_cast<double>(f.segments) : 0.0;
  j["engine_restarts_from_image"] = f.restarts;
  j["resumes_from_file"] = f.resumes;
  j["rebuilds"] = e.stats().rebuilds;
  j["wall_seconds"] = f.wall_seconds;
  j["cpu_seconds"] = f.cpu_seconds;
  j["collisions_per_cpu_second"] =
      f.cpu_seconds > 0 ? static_cast<double>(e.collisions() - f.start_collisions) / f.cpu_seconds
                        : 0.0;
  j["tolerances"] = {{"overlap", kOverlapTolerance},
                     {"momentum", kMomentumTolerance},
                     {"energy", kEnergyTolerance}};
  return j;
}

double number(const char* s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (!end || *end || !(v >= 0)) {
    std::fprintf(stderr, "granshear_soak: %s needs a non-negative number, got '%s'\n", what, s);
    std::exit(2);
  }
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> const char* {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "granshear_soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--out")
      o.out = next();
    else if (a == "--collisions")
      o.collisions = number(next(), "--collisions");
    else if (a == "--segment")
      o.segment = number(next(), "--segment");
    else if (a == "--melt")
      o.melt = number(next(), "--melt");
    else if (a == "--N")
      o.N = static_cast<std::int64_t>(number(next(), "--N"));
    else if (a == "--density")
      o.density = number(next(), "--density");
    else if (a == "--alpha")
      o.alpha = number(next(), "--alpha");
    else if (a == "--seed")
      o.seed = static_cast<std::uint64_t>(number(next(), "--seed"));
    else if (a == "--restart-every")
      o.restart_every = static_cast<int>(number(next(), "--restart-every"));
    else if (a == "--resume")
      o.resume = true;
    else {
      std::fprintf(stderr, "granshear_soak: unknown argument '%s' (see tools/soak.cpp)\n",
                   a.c_str());
      std::exit(2);
    }
  }
  if (o.out.empty() || !(o.segment >= 1)) {
    std::fprintf(stderr, "granshear_soak: --out DIR is required, --segment >= 1\n");
    std::exit(2);
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  fs::create_directories(o.out);
  const fs::path state_file = o.out / "soak_state.bin";
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_now();
  Figures f;
  std::optional<Engine> e;
  double wall_before = 0, cpu_before = 0;
  if (o.resume && fs::exists(state_file)) {
    e.emplace(load(state_file, f, o.alpha));
    ++f.resumes;
    wall_before = f.wall_seconds;
    cpu_before = f.cpu_seconds;
    std::printf("soak: resumed from %s at %llu collisions\n", state_file.c_str(),
                static_cast<unsigned long long>(e->collisions()));
  } else {
    SystemState s = fcc_lattice(o.N, o.density);
    maxwell_velocities(s, 1.0, o.seed);
    {
      Engine melt(s, ConstantAlpha{1.0});
      melt.run(static_cast<std::uint64_t>(o.melt));
      s = melt.state();
    }
    const double T = profile_temperature(s);
    f.shear_rate = theory::energy_balance_shear_rate(o.density, T, o.alpha);
    set_shear_rate(s, f.shear_rate);
    e.emplace(s, ConstantAlpha{o.alpha});
    const SystemState s0 = e->state();
    f.start_collisions = e->collisions();
    f.start_time = e->time();
    f.start_energy = energy(s0);
    f.start_acc = e->accumulators();
    std::printf(
        "soak: N = %lld, n = %g, alpha = %g, melt %.3g collisions, T = %.6g, shear rate "
        "a = %.6g (energy balance)\n",
        static_cast<long long>(o.N), o.density, o.alpha, o.melt, T, f.shear_rate);
    save(state_file, *e, f);
  }
  std::printf("%8s %14s %12s %10s %11s %10s %10s %10s %9s\n", "segment", "collisions", "time", "T",
              "min gap", "|P|/sqrtNT", "dE seg", "dE total", "coll/s");
  const std::uint64_t end = f.start_collisions + static_cast<std::uint64_t>(o.collisions);
  std::string failure;
  while (e->collisions() < end && failure.empty()) {
    const SystemState sa = e->state();
    const Accumulators aa = e->accumulators();
    const double ea = energy(sa);
    const double ta = e->time();
    const double c_seg0 = cpu_now();
    const std::uint64_t target =
        std::min<std::uint64_t>(end, e->collisions() + static_cast<std::uint64_t>(o.segment));
    const StopReason why = e->run(target);
    const double seg_cpu = cpu_now() - c_seg0;
    if (why != StopReason::kCollisions) failure = "the engine stopped early (no events)";
    const SystemState sb = e->state();
    const Accumulators ab = e->accumulators();
    const double eb = energy(sb);
    const double a = f.shear_rate;
    // Energy bookkeeping, this segment and since the start of shear.
    auto mismatch = [&](double e0, double e1, const Accumulators& x0, const Accumulators& x1) {
      const double work = -a * ((x1.kinetic.xy - x0.kinetic.xy) + (x1.virial.xy - x0.virial.xy));
      const double loss = x1.energy_loss - x0.energy_loss;
      return std::fabs((e1 - e0) - (work - loss)) / std::max({std::fabs(work), loss, 1e-300});
    };
    const double err_seg = mismatch(ea, eb, aa, ab);
    const double err_tot = mismatch(f.start_energy, eb, f.start_acc, ab);
    const double T = profile_temperature(sb);
    const double p = norm(momentum(sb)) / std::sqrt(static_cast<double>(o.N) * T);
    std::uint64_t pairs = 0;
    const double dmin = simulation::min_pair_distance(sb, &pairs);
    if (f.overlap_checks == 0) {
      const double brute = simulation::min_pair_distance_all(sb);
      if (brute != dmin) {
        failure = "cell search and O(N^2) search disagree: " + std::to_string(dmin) + " vs " +
                  std::to_string(brute);
      }
    }
    ++f.overlap_checks;
    f.pair_checks += pairs;
    ++f.segments;
    f.min_gap = std::min(f.min_gap, dmin - 1.0);
    f.max_momentum = std::max(f.max_momentum, p);
    f.max_energy_error_segment = std::max(f.max_energy_error_segment, err_seg);
    f.max_energy_error_total = std::max(f.max_energy_error_total, err_tot);
    f.T_min = std::min(f.T_min, T);
    f.T_max = std::max(f.T_max, T);
    f.T_sum += T;
    if (failure.empty()) {
      if (!(dmin - 1.0 > -kOverlapTolerance))
        failure = "overlap: smallest gap " + std::to_string(dmin - 1.0);
      else if (!(p < kMomentumTolerance))
        failure = "momentum not conserved: |P|/sqrt(NT) = " + std::to_string(p);
      else if (!(err_seg < kEnergyTolerance))
        failure = "energy bookkeeping off (segment): " + std::to_string(err_seg);
      else if (!(err_tot < kEnergyTolerance))
        failure = "energy bookkeeping off (cumulative): " + std::to_string(err_tot);
      else if (!(e->time() > ta))
        failure = "the clock did not advance";
      else if (!(T > 0) || !std::isfinite(T))
        failure = "temperature not finite and positive";
    }
    std::printf("%8llu %14llu %12.6g %10.6g %11.3e %10.2e %10.2e %10.2e %9.3g\n",
                static_cast<unsigned long long>(f.segments),
                static_cast<unsigned long long>(e->collisions() - f.start_collisions),
                e->time() - f.start_time, T, dmin - 1.0, p, err_seg, err_tot,
                seg_cpu > 0 ? (target - (sa.collisions)) / seg_cpu : 0.0);
    std::fflush(stdout);
    if (o.restart_every > 0 && f.segments % static_cast<std::uint64_t>(o.restart_every) == 0) {
      e.emplace(e->image(), ConstantAlpha{o.alpha});  // as a resumed run continues
      ++f.restarts;
    }
    f.wall_seconds =
        wall_before +
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    f.cpu_seconds = cpu_before + (cpu_now() - cpu0);
    save(state_file, *e, f);
    io::write_json_atomic(o.out / "soak.json", report(o, f, *e, failure.empty(), failure));
  }
  const auto j = report(o, f, *e, failure.empty(), failure);
  io::write_json_atomic(o.out / "soak.json", j);
  std::printf("%s\n", io::dump_json(j).c_str());
  if (!failure.empty()) {
    std::fprintf(stderr, "soak FAILED: %s\n", failure.c_str());
    return 1;
  }
  std::printf("soak: all checks passed\n");
  return 0;
}
