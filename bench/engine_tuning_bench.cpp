// A/B measurement of one engine option on a shared, noisy machine: two engines start from the
// same prepared state, one with the option off and one with it on, and run the same trajectory
// (options never change results; checked at the end) in alternating chunks, so both see the same
// interference. Prints one JSON object: CPU seconds and collisions per CPU-second of each.
// Usage: engine_tuning_bench --system NAME --option renumber|prefetch|events_per_bucket
//                            [--values A B] [--scale S] [--chunks K]
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "engine/event_engine.hpp"
#include "engine/initial_state.hpp"
#include "rules/constant_alpha.hpp"

using namespace granshear;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
         1e-6 * u.ru_stime.tv_usec;
}

struct System {
  const char* name;
  std::int64_t n;
  double density, alpha, shear_rate;
};

void set(EngineOptions& o, const std::string& opt, double v) {
  if (opt == "renumber") {
    o.renumber = static_cast<int>(v);
  } else if (opt == "prefetch") {
    o.prefetch = static_cast<int>(v);
  } else if (opt == "events_per_bucket") {
    o.events_per_bucket = v;
  } else {
    std::fprintf(stderr, "unknown option %s\n", opt.c_str());
    std::exit(2);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string sys_name = "dilute_elastic", opt = "prefetch";
  double a = 0, b = 1, scale = 1;
  int chunks = 20;
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--system") && k + 1 < argc)
      sys_name = argv[++k];
    else if (!std::strcmp(argv[k], "--option") && k + 1 < argc)
      opt = argv[++k];
    else if (!std::strcmp(argv[k], "--values") && k + 2 < argc) {
      a = std::atof(argv[++k]);
      b = std::atof(argv[++k]);
    } else if (!std::strcmp(argv[k], "--scale") && k + 1 < argc)
      scale = std::atof(argv[++k]);
    else if (!std::strcmp(argv[k], "--chunks") && k + 1 < argc)
      chunks = std::atoi(argv[++k]);
    else {
      std::fprintf(
          stderr, "usage: %s --system NAME --option NAME [--values A B] [--scale S] [--chunks K]\n",
          argv[0]);
      return 2;
    }
  }
  const System systems[] = {
      {"dilute_elastic", 13500, 0.25, 1.0, 0.0},
      {"dilute_sheared", 13500, 0.25, 0.7, 1.0},
      {"dense_elastic", 13500, 0.85, 1.0, 0.0},
      {"phi049_elastic", 10976, 0.49 * 6 / M_PI, 1.0, 0.0},
      {"large_dilute_elastic", 256000, 0.25, 1.0, 0.0},
      {"huge_dilute_sheared", 1000188, 0.25, 0.7, 1.0},
  };
  const System* sys = nullptr;
  for (const System& s : systems)
    if (sys_name == s.name) sys = &s;
  if (sys == nullptr) {
    std::fprintf(stderr, "unknown system %s\n", sys_name.c_str());
    return 2;
  }

  SystemState s = fcc_lattice(sys->n, sys->density);
  maxwell_velocities(s, 1.0, 1);
  {
    EventEngine<ConstantAlpha> melt(s, ConstantAlpha{1.0});
    melt.run(static_cast<std::uint64_t>(10 * sys->n));
    s = melt.state();
  }
  set_shear_rate(s, sys->shear_rate);
  if (sys->shear_rate != 0 || sys->alpha != 1) {
    EventEngine<ConstantAlpha> prep(s, ConstantAlpha{sys->alpha});
    prep.run(prep.collisions() + static_cast<std::uint64_t>(10 * sys->n));
    s = prep.state();
  }
  EngineOptions oa, ob;
  set(oa, opt, a);
  set(ob, opt, b);
  EventEngine<ConstantAlpha> ea(s, ConstantAlpha{sys->alpha}, oa),
      eb(s, ConstantAlpha{sys->alpha}, ob);
  const std::uint64_t per_chunk = static_cast<std::uint64_t>(scale * sys->n * 5);
  double cpu_a = 0, cpu_b = 0;
  for (int c = 0; c < chunks; ++c) {
    const std::uint64_t target = s.collisions + (c + 1) * per_chunk;
    // Alternate which goes first, so neither always follows the other's cache footprint.
    for (int w = 0; w < 2; ++w) {
      const bool first_a = ((c + w) & 1) == 0;
      EventEngine<ConstantAlpha>& e = first_a ? ea : eb;
      const double t0 = cpu_seconds();
      e.run(target);
      (first_a ? cpu_a : cpu_b) += cpu_seconds() - t0;
    }
  }
  const SystemState ra = ea.state(), rb = eb.state();
  const bool same = ra.r == rb.r && ra.v == rb.v && ra.time == rb.time;
  const double coll = static_cast<double>(chunks) * per_chunk;
  std::printf(
      "{\"system\": \"%s\", \"N\": %lld, \"option\": \"%s\", \"a\": %g, \"b\": %g, \"collisions\": "
      "%.0f, "
      "\"cpu_a\": %.3f, \"cpu_b\": %.3f, \"rate_a\": %.4g, \"rate_b\": %.4g, \"b_over_a\": %.3f, "
      "\"identical_results\": %s}\n",
      sys->name, static_cast<long long>(sys->n), opt.c_str(), a, b, coll, cpu_a, cpu_b,
      coll / cpu_a, coll / cpu_b, cpu_a / cpu_b, same ? "true" : "false");
  return same ? 0 : 1;
}
