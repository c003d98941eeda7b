// Rough spheres in the engine (docs/rough-spheres.md): conservation with alpha = 1, beta = 1;
// beta = -1 reproduces the smooth engine collision for collision; the homogeneous cooling state
// reaches the predicted ratio T_rot / T_tr.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/initial_state.hpp"
#include "rules/tc_model.hpp"
#include "support/engine_fixtures.hpp"
#include "theory/rough_cooling.hpp"

namespace granshear {
namespace {

using RoughEngine = EventEngine<ConstantAlpha, RoughSpheres>;

double rotational_energy(const SystemState& s, double inertia) {
  double e = 0;
  for (const Vec3& w : s.omega) e += 0.5 * inertia * norm2(w);
  return e;
}

// alpha = 1, beta = 1 (and beta = -1): every collision conserves translational + rotational
// energy exactly in exact arithmetic; the engine keeps it to round-off over 2e5 collisions
// (measured 1e-14 relative), with energy flowing between the two (spins start at T_rot = 0.3,
// far from equipartition). Momentum is conserved to round-off too. For beta = 0.5 the energy
// lost equals the engine's accumulated loss (energy_loss) to round-off.
TEST(RoughEngine, ElasticRoughConservesTotalEnergyAndMomentum) {
  for (const double shear : {0.0, 0.5}) {
    for (const double beta : {1.0, -1.0, 0.5}) {
      SystemState s0 = testing::melted_fluid(500, 0.3, shear, 41);
      const RoughSpheres m{beta, 0.4};
      const double I = 0.4 / 4;
      maxwell_spins(s0, 0.3, I, 5);
      RoughEngine e(s0, ConstantAlpha{1.0}, m);
      const double e0 = testing::peculiar_energy(s0) + rotational_energy(s0, I);
      const double r0 = rotational_energy(s0, I);
      const Vec3 p0 = testing::total_momentum(s0);
      e.run(200000);
      const SystemState s1 = e.state();
      const double e1 = testing::peculiar_energy(s1) + rotational_energy(s1, I);
      const double loss = e.accumulators().energy_loss;
      std::printf(
          "a = %g, beta = %g: E_rot %g -> %g, relative total energy change %.2e, "
          "loss %.6g\n",
          shear, beta, r0, rotational_energy(s1, I), (e1 - e0) / e0, loss);
      if (beta == 1.0 && shear == 0.0) {
        EXPECT_GT(rotational_energy(s1, I), 2 * r0);
      }
      if (beta == -1.0) {
        EXPECT_EQ(s1.omega, s0.omega);
      }
      if (shear == 0.0) {
        // Sheared boxes heat up (viscous heating): conservation is checked without shear.
        EXPECT_NEAR(e1, e0 - loss, 1e-11 * e0);
        if (beta != 0.5) {
          EXPECT_EQ(loss, 0.0);
        }
        const Vec3 p1 = testing::total_momentum(s1);
        EXPECT_LT(norm(p1 - p0), 1e-10);
      } else {
        // Peculiar momentum stays zero under shear (the images move with +-a L).
        EXPECT_LT(std::fabs(testing::total_momentum(s1).y - p0.y), 1e-10);
        EXPECT_LT(std::fabs(testing::total_momentum(s1).z - p0.z), 1e-10);
      }
    }
  }
}

// beta = -1: the rough engine is the smooth engine, event for event: the same collision times
// exactly, the same pairs (every sphere's counter), and in the end the same state bit for bit,
// with every spin unchanged. Sheared and inelastic, TC model, across strain wraps and rebases.
template <class Rule>
void same_events(const SystemState& s0, const Rule& rule, int collisions) {
  EngineOptions opt;
  opt.rebase_every_collisions = 997;
  EventEngine<Rule> smooth(s0, rule, opt);
  EventEngine<Rule, RoughSpheres> rough(s0, rule, RoughSpheres{-1.0, 0.4}, opt);
  const std::size_t n = s0.size();
  for (int c = 1; c <= collisions; ++c) {
    smooth.run(smooth.collisions() + 1);
    rough.run(rough.collisions() + 1);
    ASSERT_EQ(rough.time(), smooth.time()) << "collision " << c;
    if (c % 50 == 0 || c == collisions) {
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(rough.collision_count(static_cast<int>(i)),
                  smooth.collision_count(static_cast<int>(i)))
            << "collision " << c << ", sphere " << i;
      }
    }
  }
  const SystemState a = smooth.state(), b = rough.state();
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.image, b.image);
  EXPECT_EQ(b.omega, s0.omega);
  EXPECT_EQ(smooth.stats().events, rough.stats().events);
  EXPECT_EQ(smooth.accumulators().energy_loss, rough.accumulators().energy_loss);
  EXPECT_GE(smooth.stats().rebuilds, 5u);
}

TEST(RoughEngine, BetaMinusOneIsTheSmoothEngineCollisionForCollision) {
  SystemState s0 = testing::melted_fluid(500, 0.25, 1.0, 42);
  maxwell_spins(s0, 1.0, 0.1, 6);
  same_events(s0, ConstantAlpha{0.7}, 20000);
  SystemState s1 = testing::melted_fluid(256, 0.5, 0.0, 43);
  maxwell_spins(s1, 1.0, 0.1, 7);
  same_events(s1, TCModel{0.6, 1e-3}, 20000);
}

// The homogeneous cooling state (docs/rough-spheres.md section 3): after a transient of some
// collisions per sphere, T_rot / T_tr stays at the constant r(alpha, beta, q) of the Maxwellian
// theory (Huthmann & Zippelius 1997; Luding, Huthmann, McNamara & Zippelius 1998).
//
// Measurement: N = 4000 at n = 0.05 (dilute: the Boltzmann theory's regime, and a box small
// against the clustering length over the run), velocities and spins at T = 1. The ratio relaxes
// at a rate (4/3) B (1 + 1/r^2) per collision per sphere (0.16 .. 0.5 here): 15 collisions per
// sphere are discarded, then the ratio is sampled every collision per sphere for 20 more. Each
// of kRuns independent runs (own seeds) gives one time average; the standard error is that of
// the mean over the runs (independent by construction, so no correlation time enters), and the
// test asks |mean - r| < 4 standard errors (Student t with 5 degrees of freedom: p = 0.01).
// The three pairs are rough (beta >= 0.7), where the Maxwellian approximation is accurate
// (measured within 0.4 %, 1.2 standard errors); at medium and small roughness the measured ratio
// lies 1.5 to 4.5 % below it (e.g. alpha = 0.9, beta = 0: -2.3 %, 4.6 standard errors; alpha =
// 0.8, beta = 0: -4.4 %, 16), the non-Gaussian correction that the Maxwellian theory neglects
// (docs/rough-spheres.md section 3 lists the measurements).
TEST(RoughEngine, HomogeneousCoolingReachesThePredictedTemperatureRatio) {
  struct Case {
    double alpha, beta;
  };
  constexpr int kRuns = 6, kTransient = 15, kSamples = 20;
  constexpr double q = 0.4, I = q / 4;
  for (const Case cs : {Case{0.8, 1.0}, Case{0.9, 0.8}, Case{0.95, 0.7}}) {
    const double predicted = theory::rough_hcs_temperature_ratio(cs.alpha, cs.beta, q);
    std::vector<double> means;
    for (int run = 0; run < kRuns; ++run) {
      SystemState s = testing::melted_fluid(4000, 0.05, 0.0, 100 + run, 5);
      maxwell_spins(s, 1.0, I, 200 + run);
      const std::uint64_t n = s.size();
      RoughEngine e(s, ConstantAlpha{cs.alpha}, RoughSpheres{cs.beta, q});
      e.run(e.collisions() + kTransient * n / 2);
      double sum = 0;
      int samples = 0;
      for (int k = 0; k < kSamples; ++k) {
        e.run(e.collisions() + n / 2);
        const SystemState st = e.state();
        sum += spin_temperature(st, I) / profile_temperature(st);
        ++samples;
      }
      means.push_back(sum / samples);
    }
    double m = 0, v = 0;
    for (double x : means) m += x / kRuns;
    for (double x : means) v += (x - m) * (x - m) / (kRuns - 1);
    const double se = std::sqrt(v / kRuns);
    std::printf(
        "alpha = %g, beta = %g: T_rot/T_tr = %.4f +- %.4f (%d runs), predicted %.4f, "
        "difference %.2f standard errors (%.2f %%)\n",
        cs.alpha, cs.beta, m, se, kRuns, predicted, (m - predicted) / se,
        100 * (m - predicted) / predicted);
    EXPECT_LT(std::fabs(m - predicted), 4 * se) << "alpha " << cs.alpha << ", beta " << cs.beta;
  }
}

}  // namespace
}  // namespace granshear
