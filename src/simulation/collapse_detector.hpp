#pragma once
// Inelastic collapse, detected by the run driver from the engine's public API.
//
// Inelastic collapse (McNamara & Young 1992, 1994): a few grains collide infinitely often in a
// finite time, so an event-driven simulation makes collisions but no progress in time. In the
// engine this shows as the clock standing still (to the last digit) while the collision count
// runs on. The driver cannot fix that (only the collision rule can: the TC model of Luding &
// McNamara, rules/tc_model.hpp, `tc = ...` in a stage), but it can stop with a clear error
// instead of burning the rest of the run on a frozen clock.
//
// The test runs over windows of collisions (at least kCollapseMinWindow and
// kCollapseWindowPerGrain per grain, so each window is a few dozen collisions per grain):
//   1. Time: the simulated time the window advanced is below kCollapseTimeFraction of what
//      the same number of collisions takes in a homogeneous gas at the current temperature
//      (Enskog collision frequency, see enskog_collision_frequency), AND
//   2. Concentration: the fewest grains that carry kCollapseShare of the window's collisions
//      (from the engine's per-grain collision counters before and after) are at most
//      max(kCollapseMinGrains, kCollapseGrainFraction * N).
// Both must hold. Clustering alone (dense regions colliding 10-100 times faster than the mean)
// fails 1; a homogeneous gas fails 2 (90% of its collisions are spread over ~70% of the grains).
// The detector only observes: it never changes the trajectory, and it keeps no state that a
// checkpoint would need (a resumed run starts a new window).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace granshear::simulation {

// --- thresholds ------------------------------------------------------------------------------

// Time criterion. In a collapse the window's time advance is 0 or a few ulps (ratios < 1e-12
// in the tests); a strongly clustered but healthy gas runs at most ~100 times the homogeneous
// rate (contact value chi grows 10x from n = 0.25 to a random-close-packed cluster, and
// clusters are colder, which slows them). 1e-3 leaves an order of magnitude on both sides.
inline constexpr double kCollapseTimeFraction = 1e-3;
// Concentration criterion: the smallest set of grains carrying this share of the window's
// collision participations (2 per collision) ...
inline constexpr double kCollapseShare = 0.9;
// ... must be at most this fraction of the grains (or kCollapseMinGrains for small systems).
// A homogeneous gas needs ~70% of its grains for 90% of its collisions (per-grain counts are
// close to Poisson with a mean of 2 * kCollapseWindowPerGrain = 40); a collapse is a handful of
// grains (1 to 10 in the tests: one grain takes part in every collision of the window, its
// partners share the rest).
inline constexpr double kCollapseGrainFraction = 0.01;
inline constexpr std::size_t kCollapseMinGrains = 16;
// Window length: long enough that every grain of a healthy gas collides a few dozen times
// (so the concentration measure is not noise), short enough to stop within a second or two.
inline constexpr std::uint64_t kCollapseMinWindow = 10000;
inline constexpr std::uint64_t kCollapseWindowPerGrain = 20;
// Suggested TC time: this fraction of the mean free time 1/omega at the temperature of the
// collapse. Collisions of a healthy gas are separated by ~1/omega, so they are almost never
// affected (a fraction ~1e-3 of them sees a partner that collided less than tc ago), while a
// collapsing cluster, whose collisions come ever faster, is made elastic long before its
// intervals reach round-off. The collapse tests (tests/cli/test_faults.py, CollapseAndTc) run
// with the suggested value.
inline constexpr double kSuggestedTcFraction = 1e-3;
// How many of the collapsing grains the message lists.
inline constexpr std::size_t kCollapseGrainsListed = 8;

// Enskog collision frequency per grain, omega = 4 sqrt(pi) n chi(phi) sqrt(T)  (m = sigma = 1;
// chi the Carnahan-Starling contact value; phi = pi n / 6). Mean free time = 1 / omega.
// Disks (dimension 2, n = N / L^2): omega = 2 sqrt(pi) n chi(phi) sqrt(T), chi Henderson's
// (1 - 7 phi / 16) / (1 - phi)^2, phi = pi n / 4.
double enskog_collision_frequency(double density, double temperature, int dimension = 3);

struct CollapseGrain {
  std::size_t id = 0;            // grain index (row in snapshots and trajectory frames)
  std::uint64_t collisions = 0;  // its collisions in the window
};

struct CollapseReport {
  std::uint64_t collisions = 0;         // engine collision count at detection
  double time = 0;                      // simulation time at detection
  std::uint64_t window_collisions = 0;  // collisions in the window
  double window_time = 0;               // time the window advanced
  double expected_time = 0;             // what a homogeneous gas at `temperature` would need
  double temperature = 0;               // the larger of the window's start and end values
  double mean_free_time = 0;            // 1 / omega at `temperature`
  double share = 0;                     // share of participations the grains below carry
  std::size_t grain_count = 0;          // how many grains carry that share
  std::vector<CollapseGrain> grains;    // the busiest grains, most collisions first (listed)
  double suggested_tc = 0;              // kSuggestedTcFraction * mean_free_time, 1 digit
};

class CollapseDetector {
 public:
  // n grains at number density `density` (constant: the box never changes).
  CollapseDetector(std::size_t n, double density, int dimension = 3);

  // Start a window (at a stage's start, or after a resume).
  void start(std::uint64_t collisions, double time, std::vector<std::uint32_t> counts,
             double temperature);
  // Is the window long enough to be judged at this collision count?
  bool due(std::uint64_t collisions) const;
  // Judge the window that ends here and start the next one. `temperature` is the granular
  // temperature now; `shear_rate` adds its velocity scale (a sigma)^2 to it (a sheared gas
  // collides faster than its peculiar temperature alone says). Returns a report on collapse.
  std::optional<CollapseReport> check(std::uint64_t collisions, double time,
                                      std::vector<std::uint32_t> counts, double temperature,
                                      double shear_rate);

  std::uint64_t window() const { return window_; }
  bool started() const { return started_; }

 private:
  std::size_t n_;
  double density_;
  int dimension_ = 3;
  std::uint64_t window_;
  bool started_ = false;
  std::uint64_t c0_ = 0;
  double t0_ = 0, temperature0_ = 0;
  std::vector<std::uint32_t> counts0_;
};

// The engine's per-grain collision counters (original grain ids), for any EventEngine<Rule>.
template <class Engine>
std::vector<std::uint32_t> collision_counts(const Engine& e) {
  std::vector<std::uint32_t> out(e.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = e.collision_count(static_cast<typename Engine::Id>(i));
  }
  return out;
}

// The error a run stops with: names the grains, the numbers and the TC model to use.
class CollapseError : public std::runtime_error {
 public:
  CollapseError(const CollapseReport& report, const std::string& message)
      : std::runtime_error(message), report_(report) {}
  const CollapseReport& report() const { return report_; }

 private:
  CollapseReport report_;
};

// The message of a CollapseError for stage `stage_name` (index `stage_index`) that ran with
// TC time `current_tc` (0: constant alpha); `where` lists what was saved (checkpoint etc.).
std::string collapse_message(const CollapseReport& r, const std::string& stage_name,
                             int stage_index, double current_tc, const std::string& where);

}  // namespace granshear::simulation
