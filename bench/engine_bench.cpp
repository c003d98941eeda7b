// Engine benchmark: collisions per CPU-second, ns per collision, events per collision by kind,
// stale fraction and bytes per particle, for the systems of issue 6. Every system starts from a
// melted (or steadily sheared) state, never from the crystal transient; only the measured window
// is timed, in CPU seconds of this process (the machines are shared). Prints one JSON object per
// line. peak_resident_bytes_per_particle is the process's peak resident memory (getrusage) over
// N: with --only, that of one system; without, the largest so far. Usage:
//   engine_bench [--quick] [--scale S] [--only NAME] [--n N] [--density D] [--shells]
//                [--skin S] [--span G] [--renumber R] [--rebase C] [--list]
//   --quick     a tenth of the collisions (a few minutes for the whole table)
//   --scale S   S times the default numbers of collisions
//   --only NAME one system (see --list)
//   --n N       N = 4 M^3 spheres instead of the system's own (e.g. 500: everything in cache,
//               the compute floor of the same fluid); the system name gets a suffix _nN
//   --density D the system at number density D instead (suffix _dD; bench/compare_peer.sh)
//   --shells    smooth-sphere systems on the neighbour-shell engine (EventEngine<.., .., true>,
//               docs/engine.md) instead of the cell engine (suffix _shells; the melt before
//               the measurement stays on the cell engine, so both start from the same state)
//   --skin S    the shells' skin in sigma (EngineOptions::shell_skin, default 0.5)
//   --span G    the strain a shell lives at most under shear (shell_strain_span, default 1)
//   --renumber R EngineOptions::renumber for the smooth-sphere engines (-1 automatic, 0, 1)
//   --rebase C  EngineOptions::rebase_every_collisions (0 automatic: rebuild_schedule.hpp)
// The whole table with a summary: bench/run_all.sh [--quick].
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/disk_engine.hpp"
#include "engine/event_engine.hpp"
#include "engine/initial_state.hpp"
#include "engine/mixture_engine.hpp"
#include "engine/rough_engine.hpp"
#include "rules/constant_alpha.hpp"

using namespace granshear;

namespace {

// Peak resident memory of this process so far (getrusage; Linux reports ru_maxrss in KiB): what
// the engine costs the machine, beside its own accounting of its arrays (bytes_per_particle).
double peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
         1e-6 * u.ru_stime.tv_usec;
}

// FNV-1a over the bits of the final state (positions, velocities, time, collision count): two
// builds that give the same hash ran the same trajectory bit for bit (the A/B check that an
// optimisation changed nothing).
std::uint64_t state_hash(const SystemState& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    mix(&s.r[i], sizeof(s.r[i]));
    mix(&s.v[i], sizeof(s.v[i]));
  }
  mix(&s.time, sizeof(s.time));
  mix(&s.collisions, sizeof(s.collisions));
  return h;
}

struct System {
  const char* name;
  double target;  // issue 6: collisions per CPU-second
  std::int64_t n;
  double density;
  double alpha;
  double shear_rate;
  double prepare_per_particle;  // collisions per particle before timing (melt / shear transient)
  double measure_per_particle;  // timed collisions per particle
  double beta;                  // rough spheres (q = 2/5, spins at T = 1); < -1: smooth spheres
  int dimension = 3;            // 2: hard disks (hexagonal start; density n sigma^2)
  // Binary mixture (docs/mixtures.md) if > 0: every other sphere has this diameter and mass
  // size_ratio^3, the others diameter and mass 1 (from the melted unit-sphere fluid).
  double size_ratio = 0;
};

template <class Engine>
void measure(Engine& e, const System& sys, const std::string& name, double scale);

bool g_shells = false;
EngineOptions g_options;

void run(System sys, double scale, std::int64_t n_override, double density_override) {
  std::string name = sys.name;
  if (n_override > 0) {
    sys.n = n_override;
    name += "_n" + std::to_string(n_override);
  }
  if (density_override > 0) {
    sys.density = density_override;
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, "_d%g", density_override);
    name += suffix;
  }
  if (sys.dimension == 2) {  // hard disks (docs/two-dimensions.md), behind their compiled wall
    SystemState d = hexagonal_lattice(sys.n, sys.density);
    maxwell_velocities(d, 1.0, 1, 2);
    {
      DiskEngine<ConstantAlpha> melt(d, ConstantAlpha{1.0}, SmoothDisks{});
      melt.run(static_cast<std::uint64_t>(sys.prepare_per_particle * scale * sys.n));
      d = melt.state();
    }
    set_shear_rate(d, sys.shear_rate);
    DiskEngine<ConstantAlpha> e(d, ConstantAlpha{sys.alpha}, SmoothDisks{});
    measure(e, sys, name, scale);
    return;
  }
  SystemState s = fcc_lattice(sys.n, sys.density);
  maxwell_velocities(s, 1.0, 1);
  {
    EventEngine<ConstantAlpha> melt(s, ConstantAlpha{1.0});
    melt.run(static_cast<std::uint64_t>(sys.prepare_per_particle * scale * sys.n));
    s = melt.state();
  }
  set_shear_rate(s, sys.shear_rate);
  if (sys.size_ratio > 0) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double d = i % 2 ? sys.size_ratio : 1.0;
      s.diameter.push_back(d);
      s.mass.push_back(d * d * d);
      s.species.push_back(static_cast<std::int32_t>(i % 2));
    }
    MixtureEngine<ConstantAlpha> e(s, ConstantAlpha{sys.alpha}, Mixture{});
    measure(e, sys, name, scale);
  } else if (sys.beta < -1 && g_shells) {
    EventEngine<ConstantAlpha, SmoothSpheres, true> e(s, ConstantAlpha{sys.alpha}, SmoothSpheres{},
                                                      g_options);
    measure(e, sys, name + "_shells", scale);
  } else if (sys.beta < -1) {
    EventEngine<ConstantAlpha> e(s, ConstantAlpha{sys.alpha}, g_options);
    measure(e, sys, name, scale);
  } else {
    maxwell_spins(s, 1.0, 0.1, 2);
    RoughEngine<ConstantAlpha> e(s, ConstantAlpha{sys.alpha}, RoughSpheres{sys.beta, 0.4});
    measure(e, sys, name, scale);
  }
}

// Mean neighbour-list length of a shell engine (0 for the others).
template <class Engine>
double shell_neighbours(const Engine& e) {
  if constexpr (requires { e.mean_shell_neighbours(); }) {
    return e.mean_shell_neighbours();
  } else {
    return 0;
  }
}

template <class Engine>
void measure(Engine& e, const System& sys, const std::string& name, double scale) {
  if (sys.shear_rate != 0 || sys.alpha != 1) {
    // Reach the steady (or cooling) regime of the measured rule first.
    e.run(e.collisions() + static_cast<std::uint64_t>(sys.prepare_per_particle * scale * sys.n));
  }
  const EngineStats st0 = e.stats();
  const std::uint64_t c0 = e.collisions();
  const double t0 = cpu_seconds();
  e.run(c0 + static_cast<std::uint64_t>(sys.measure_per_particle * scale * sys.n));
  const double cpu = cpu_seconds() - t0;
  const EngineStats st = e.stats();
  const double coll = static_cast<double>(e.collisions() - c0);
  const double events = static_cast<double>(st.events - st0.events);
  const SystemState out = e.state();
  std::printf(
      "{\"system\": \"%s\", \"N\": %lld, \"density\": %.6g, \"packing_fraction\": %.6g, "
      "\"alpha\": %.6g, \"shear_rate\": %.6g, \"collisions\": %.0f, \"cpu_seconds\": %.4f, "
      "\"collisions_per_cpu_second\": %.4g, \"ns_per_collision\": %.1f, "
      "\"events_per_collision\": {\"total\": %.3f, \"collision\": %.3f, \"stale\": %.3f, "
      "\"cell_crossing\": %.3f, \"rebuild\": %.5f}, \"stale_fraction\": %.4f, "
      "\"pair_tests_per_collision\": %.2f, \"second_best_used_per_collision\": %.3f, "
      "\"bytes_per_particle\": %.1f, \"peak_resident_bytes_per_particle\": %.1f, "
      "\"temperature\": %.4f, \"target_collisions_per_cpu_second\": %.3g, "
      "\"shell_neighbours\": %.2f, \"state_hash\": \"%016llx\"}\n",
      name.c_str(), static_cast<long long>(sys.n), sys.density,
      M_PI * sys.density / (sys.dimension == 2 ? 4 : 6), sys.alpha, sys.shear_rate, coll, cpu,
      coll / cpu, 1e9 * cpu / coll, events / coll, (st.collisions - st0.collisions) / coll,
      (st.stale - st0.stale) / coll, (st.crossings - st0.crossings) / coll,
      (st.rebuilds - st0.rebuilds) / coll, (st.stale - st0.stale) / events,
      (st.pair_tests - st0.pair_tests) / coll, (st.promoted - st0.promoted) / coll,
      e.bytes_per_particle(), peak_resident_bytes() / static_cast<double>(sys.n),
      profile_temperature(out, sys.dimension), sys.target, shell_neighbours(e),
      static_cast<unsigned long long>(state_hash(out)));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  double scale = 1.0;
  std::string only;
  bool list = false;
  std::int64_t n_override = 0;
  double density_override = 0;
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--quick")) {
      scale = 0.1;
    } else if (!std::strcmp(argv[k], "--only") && k + 1 < argc) {
      only = argv[++k];
    } else if (!std::strcmp(argv[k], "--scale") && k + 1 < argc) {
      scale = std::atof(argv[++k]);
    } else if (!std::strcmp(argv[k], "--n") && k + 1 < argc) {
      n_override = std::atoll(argv[++k]);
      if (!fcc_cells(n_override)) {
        std::fprintf(stderr, "--n: N must be 4 M^3 (500, 864, 4000, ...)\n");
        return 2;
      }
    } else if (!std::strcmp(argv[k], "--density") && k + 1 < argc) {
      density_override = std::atof(argv[++k]);
      if (!(density_override > 0 && density_override < 1.2)) {
        std::fprintf(stderr, "--density: n sigma^3 must be in (0, 1.2) (the fluid and beyond)\n");
        return 2;
      }
    } else if (!std::strcmp(argv[k], "--shells")) {
      g_shells = true;
    } else if (!std::strcmp(argv[k], "--skin") && k + 1 < argc) {
      g_options.shell_skin = std::atof(argv[++k]);
    } else if (!std::strcmp(argv[k], "--renumber") && k + 1 < argc) {
      g_options.renumber = std::atoi(argv[++k]);
    } else if (!std::strcmp(argv[k], "--rebase") && k + 1 < argc) {
      g_options.rebase_every_collisions = std::strtoull(argv[++k], nullptr, 10);
    } else if (!std::strcmp(argv[k], "--span") && k + 1 < argc) {
      g_options.shell_strain_span = std::atof(argv[++k]);
    } else if (!std::strcmp(argv[k], "--list")) {
      list = true;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--quick] [--scale S] [--only NAME] [--n N] [--density D] [--shells] "
                   "[--skin S] [--span G] [--renumber R] [--rebase C] [--list]\n",
                   argv[0]);
      return 2;
    }
  }
  // N = 10976 = 4 * 14^3 stands for "N = 10^4" (FCC start); N = 1000188 = 4 * 63^3 for 10^6.
  const std::vector<System> systems = {
      {"dilute_elastic", 3e6, 13500, 0.25, 1.0, 0.0, 20, 100, -2},
      {"dilute_sheared", 2e6, 13500, 0.25, 0.7, 1.0, 20, 100, -2},
      {"dense_elastic", 2.5e6, 13500, 0.85, 1.0, 0.0, 20, 100, -2},
      {"phi049_elastic", 2.5e6, 10976, 0.49 * 6 / M_PI, 1.0, 0.0, 50, 100, -2},
      {"large_dilute_elastic", 1.2e6, 256000, 0.25, 1.0, 0.0, 10, 20, -2},
      {"huge_dilute_sheared", 1e6, 1000188, 0.25, 0.7, 1.0, 5, 10, -2},
      // Rough spheres (docs/rough-spheres.md): the study's sheared system with beta = 0.5.
      {"rough_sheared", 2e6, 13500, 0.25, 0.7, 1.0, 20, 100, 0.5},
      // Hard disks (docs/two-dimensions.md): N = 12480 (104 x 120 hexagonal) at area fraction
      // 0.4 (n = 0.509), elastic and sheared at alpha = 0.7 (a = 1, as the 3-D systems).
      {"disks_elastic", 3e6, 12480, 1.6 / M_PI, 1.0, 0.0, 20, 100, -2, 2},
      {"disks_sheared", 2e6, 12480, 1.6 / M_PI, 0.7, 1.0, 20, 100, -2, 2},
      // Binary mixtures (docs/mixtures.md): size ratio 0.8, masses ~ d^3, beside the smooth
      // dilute_elastic and dilute_sheared systems (same N and number density).
      {"binary_elastic", 2e6, 13500, 0.25, 1.0, 0.0, 20, 100, -2, 3, 0.8},
      {"binary_sheared", 2e6, 13500, 0.25, 0.7, 1.0, 20, 100, -2, 3, 0.8},
  };
  if (list) {
    for (const System& sys : systems) std::printf("%s\n", sys.name);
    return 0;
  }
  bool found = false;
  for (const System& sys : systems) {
    if (only.empty() || only == sys.name) {
      run(sys, scale, n_override, density_override);
      found = true;
    }
  }
  if (!found) {
    std::fprintf(stderr, "no system named '%s' (see --list)\n", only.c_str());
    return 2;
  }
  return 0;
}
