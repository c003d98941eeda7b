// Micro-benchmarks of the engine's innermost pieces (Google Benchmark): the pair prediction with
// the Lees-Edwards minimum image, and the calendar queue's set/pop cycle. They tell how a change
// to one kernel moves its cost per call; the whole-engine figures come from engine_bench.
//
//   build/bench/micro_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "core/lees_edwards.hpp"
#include "engine/calendar_queue.hpp"
#include "engine/pair_prediction.hpp"

namespace {

using granshear::CalendarQueue;
using granshear::LeesEdwards;
using granshear::Particle;
using granshear::Vec3;

// Random spheres in a cube of side L with thermal velocities (fixed seed).
std::vector<Particle> random_particles(std::size_t n, double L, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-L / 2, L / 2);
  std::normal_distribution<double> vel(0.0, 1.0);
  std::vector<Particle> p(n);
  for (Particle& q : p) {
    q.r = Vec3{pos(rng), pos(rng), pos(rng)};
    q.v = Vec3{vel(rng), vel(rng), vel(rng)};
  }
  return p;
}

// One predict_pair call on near neighbours (sheared when state.range(0) == 1).
void BM_PredictPair(benchmark::State& state) {
  const double L = 12.0;
  const LeesEdwards le{L, state.range(0) == 1 ? 1.0 : 0.0, 0.1};
  const std::vector<Particle> p = random_particles(1024, 1.5, 7);
  double sum = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const Particle& a = p[i & 1023];
    const Particle& b = p[(i * 7 + 3) & 1023];
    sum += granshear::predict_pair(a, b, le, 1.0 / L, 1.0) < granshear::kNever ? 1.0 : 0.0;
    ++i;
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PredictPair)->Arg(0)->Arg(1)->ArgName("sheared");

// The engine's queue pattern: pop the earliest event and reschedule it a short random time later
// (one event per id), for n ids; items are pop + set pairs.
void BM_CalendarQueueCycle(benchmark::State& state) {
  const auto n = static_cast<CalendarQueue::Id>(state.range(0));
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> dt(1.0);
  CalendarQueue q;
  q.reset(n, 0.0, 1.0 / 32, n);
  for (CalendarQueue::Id id = 0; id < n; ++id) q.set(id, dt(rng));
  for (auto _ : state) {
    const CalendarQueue::Id id = q.top();
    const double t = q.key(id);
    q.pop();
    q.set(id, t + dt(rng));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CalendarQueueCycle)->Arg(1 << 10)->Arg(1 << 14)->Arg(1 << 20);

}  // namespace

BENCHMARK_MAIN();
