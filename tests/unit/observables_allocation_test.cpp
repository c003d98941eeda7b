// The per-sample observables allocate nothing after construction (they run every sampling
// interval of long runs): global operator new is counted around repeated calls.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "observables/blocking.hpp"
#include "observables/fourier_modes.hpp"
#include "observables/local_temperature.hpp"
#include "observables/pressure.hpp"
#include "observables/profiles.hpp"
#include "observables/running_stats.hpp"
#include "observables/sine_fit.hpp"
#include "observables/temperature.hpp"
#include "unit/observables_synthetic.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// Replacing the global operators with malloc/free is the standard way to count allocations; GCC 12
// (with the sanitizers' inlining) still reports the free() inside operator delete as a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace obs = granshear::observables;

TEST(ObservablesAllocation, SamplingIsAllocationFree) {
  const auto s = obs::testing::maxwellian_snapshot(2000, 20.0, 1.0, 0.5, 1);
  obs::FourierModes fm({1, 2, 3});
  obs::LocalFlowTemperature lt(8);
  obs::Profiles pr(16);
  obs::BlockingAccumulator blk;
  obs::RunningStats rs;
  const long before = g_allocations.load();
  double sink = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto kt = obs::kinetic_temperature(s);
    sink += kt.T;
    sink += fm.measure(s)[0].field[0].re();
    sink += lt.measure(s).T;
    pr.measure(s);
    sink += pr.along_z().T[0];
    sink += obs::kinetic_pressure_tensor(s).xy;
    sink += obs::reduced_rheology(obs::kinetic_pressure_tensor(s), 0.25, kt.T, 0.5).Z;
    sink += obs::fit_peculiar_vx_vs_z(s).A;
    blk.add(kt.T);
    rs.add(kt.T);
    sink += blk.result().std_error + rs.mean();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  volatile double keep = sink;  // keep the calls from being optimised away
  (void)keep;
}
