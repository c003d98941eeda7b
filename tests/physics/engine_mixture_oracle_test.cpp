// The mixture engine, EventEngine<Rule, Mixture>, against the independent brute-force oracle
// (src/oracle/brute_force_engine.hpp with oracle::Sizes, its own contact distance per pair, root
// and reduced-mass impulse): event by event the same pair exactly and the same time, and at the
// end of every segment the same positions, velocities and energy lost. Binary and continuous
// mixtures, sheared and not, elastic and inelastic, with strain wraps and time rebases, and a
// Lubachevsky-Stillinger growth run (the growing contact distance).
//
// Segments and tolerances as in engine_oracle_test.cpp (the argument is the same: the two
// programs round differently and hard-sphere dynamics amplify round-off; restarting the oracle
// from the engine's state every 2 collisions per sphere keeps the difference near round-off, and
// a wrong contact distance, impulse or mass shows up as another pair or an O(1) difference).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "oracle/brute_force_engine.hpp"
#include "rules/tc_model.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

constexpr int kSegment = 2;
constexpr double kTimeTol = 1e-9;
constexpr double kStateTol = 1e-8;

// A melted fluid of unit spheres made a mixture: sphere i gets diameter d[i % d.size()] <= 1
// (so nothing overlaps) and mass d^3 * mass_factor[i % size].
SystemState binary(std::int64_t n, double density, double shear, std::uint64_t seed,
                   std::vector<double> d, std::vector<double> m) {
  SystemState s = testing::melted_fluid(n, density, shear, seed);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.diameter.push_back(d[i % d.size()]);
    s.mass.push_back(m[i % m.size()]);
    s.species.push_back(static_cast<std::int32_t>(i % d.size()));
  }
  return s;
}
SystemState continuous(std::int64_t n, double density, double shear, std::uint64_t seed) {
  SystemState s = testing::melted_fluid(n, density, shear, seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.6, 1.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = u(rng);
    s.diameter.push_back(d);
    s.mass.push_back(d * d * d);
  }
  return s;
}

struct Summary {
  int events = 0;
  std::uint64_t rebuilds = 0;
  double max_dt = 0, max_dr = 0, max_dv = 0;
};

template <class Rule>
Summary compare(const SystemState& s0, const Rule& rule, int events, std::uint64_t rebase_every,
                double growth = 0, double grid_diameter = 0, int per_sphere = kSegment) {
  Summary sum;
  EngineOptions opt;
  opt.rebase_every_collisions = rebase_every;
  Mixture model;
  model.growth = growth;
  model.grid_diameter = grid_diameter;
  EventEngine<Rule, Mixture> fast(s0, rule, model, opt);
  const std::size_t n = s0.size();
  const int segment = per_sphere * static_cast<int>(n) / 2;
  const oracle::Restitution restitution = oracle::restitution_of(rule);
  while (sum.events < events) {
    const SystemState start = fast.state();
    std::vector<std::uint64_t> base(n);
    for (std::size_t i = 0; i < n; ++i) base[i] = fast.collision_count(static_cast<int>(i));
    const std::uint64_t rebuilds0 = fast.stats().rebuilds;
    const double loss0 = fast.accumulators().energy_loss;
    // The oracle's growth rate relative to the diameters at the segment's start: the engine's
    // diameters grow linearly, d(t) = d(0) (1 + g t), so relative to d(t1) the rate is
    // g / (1 + g t1).
    oracle::Sizes sizes{start.diameter, start.mass,
                        growth / (1.0 + growth * (start.time - s0.time))};
    oracle::BruteForceOracle slow(start, restitution, 1.0, {}, 3, sizes);
    for (int k = 0; k < segment && sum.events < events; ++k, ++sum.events) {
      oracle::Collision c;
      EXPECT_TRUE(slow.next_collision(c)) << "event " << sum.events;
      if (::testing::Test::HasFailure()) return sum;
      EXPECT_EQ(fast.run(fast.collisions() + 1, c.time + 10 * (1 + std::fabs(c.time))),
                StopReason::kCollisions);
      const double dt = std::fabs(fast.time() - c.time);
      sum.max_dt = std::max(sum.max_dt, dt);
      EXPECT_LT(dt, kTimeTol * std::max(1.0, std::fabs(c.time)))
          << "event " << sum.events << ": engine t = " << fast.time() << ", oracle t = " << c.time
          << " (pair " << c.i << "," << c.j << ")";
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(fast.collision_count(static_cast<int>(i)) - base[i], slow.count(i))
            << "event " << sum.events << ", sphere " << i << " (oracle pair " << c.i << "," << c.j
            << ")";
      }
      if (::testing::Test::HasFailure()) return sum;
      if (std::getenv("MIX_DEBUG")) {
        const SystemState now = fast.state();
        for (int q : {c.i, c.j}) {
          const oracle::ImageDifference d = oracle::difference_modulo_images(
              slow.position(q), slow.velocity(q), now.r[q], now.v[q], slow.box(), slow.time());
          std::printf("ev %d pair %d %d t %.12f sphere %d |dv| %.3e |dr| %.3e\n", sum.events, c.i,
                      c.j, c.time, q, norm(d.dv), norm(d.dr));
        }
      }
    }
    const SystemState end = fast.state();
    EXPECT_NEAR(end.time, slow.time(), kTimeTol * std::max(1.0, std::fabs(end.time)));
    double m_min = 1e300;
    for (double m : end.mass) m_min = std::min(m_min, m);
    const double vscale = std::sqrt(2 * slow.kinetic_energy() / (m_min * static_cast<double>(n))) +
                          std::fabs(end.shear_rate) * end.L;
    for (std::size_t i = 0; i < n; ++i) {
      const oracle::ImageDifference d = oracle::difference_modulo_images(
          slow.position(i), slow.velocity(i), end.r[i], end.v[i], slow.box(), slow.time());
      sum.max_dr = std::max(sum.max_dr, norm(d.dr));
      sum.max_dv = std::max(sum.max_dv, norm(d.dv));
      EXPECT_LT(norm(d.dr), kStateTol) << "sphere " << i << " at event " << sum.events;
      EXPECT_LT(norm(d.dv), kStateTol * vscale) << "sphere " << i << " at event " << sum.events;
      EXPECT_NEAR(end.diameter[i], slow.diameter(i), 1e-12 * end.diameter[i]) << "sphere " << i;
      EXPECT_EQ(d.ny, end.image[i][1] - start.image[i][1]) << "sphere " << i;
      EXPECT_EQ(d.nz, end.image[i][2] - start.image[i][2]) << "sphere " << i;
    }
    if (growth == 0) {
      const double loss = fast.accumulators().energy_loss - loss0;
      EXPECT_NEAR(loss, slow.energy_loss(), kStateTol * std::max(1.0, slow.energy_loss()));
    }
    sum.rebuilds += fast.stats().rebuilds - rebuilds0;
    if (::testing::Test::HasFailure()) return sum;
  }
  std::printf("events %d, rebuilds %llu, max |dt| %.2e, |dr| %.2e, |dv| %.2e\n", sum.events,
              static_cast<unsigned long long>(sum.rebuilds), sum.max_dt, sum.max_dr, sum.max_dv);
  return sum;
}

TEST(MixtureOracle, BinaryElasticUnsheared) {
  const Summary s =
      compare(binary(108, 0.25, 0.0, 31, {1.0, 0.6}, {1.0, 0.3}), ConstantAlpha{1.0}, 3000, 700);
  EXPECT_GE(s.rebuilds, 3u);
}
TEST(MixtureOracle, BinaryInelasticSheared) {
  const Summary s =
      compare(binary(108, 0.3, 1.0, 32, {1.0, 0.5}, {2.0, 0.25}), ConstantAlpha{0.8}, 3000, 150);
  EXPECT_GE(s.rebuilds, 3u);
}
TEST(MixtureOracle, BinaryMassRatioOnlyTc) {
  // Equal sizes, mass ratio 4: only the impulse differs from identical spheres.
  const Summary s =
      compare(binary(32, 0.3, 0.5, 33, {1.0}, {1.0, 4.0}), TCModel{0.7, 0.01}, 3000, 100);
  EXPECT_GE(s.rebuilds, 2u);
}
TEST(MixtureOracle, ContinuousInelasticSheared) {
  const Summary s = compare(continuous(108, 0.35, 1.0, 34), ConstantAlpha{0.9}, 3000, 200);
  EXPECT_GE(s.rebuilds, 2u);
}
TEST(MixtureOracle, GrowthElastic) {
  // Diameters grow by 2 % of their start per unit time from 0.5 and 0.4 at n = 0.25 (to
  // about 0.75 and 0.6 by the end); the grid is sized for diameter 1. The small spheres make
  // the gas dilute (mean free path ~ 10 diameters), where one collision amplifies a difference
  // about 20-fold: segments of 1 collision per sphere, as for the dilute runs of
  // engine_oracle_test.cpp.
  const Summary s = compare(binary(108, 0.25, 0.0, 35, {0.5, 0.4}, {1.0, 0.5}), ConstantAlpha{1.0},
                            1500, 300, 0.02, 1.0, 1);
  EXPECT_GE(s.rebuilds, 2u);
}

}  // namespace
}  // namespace granshear
