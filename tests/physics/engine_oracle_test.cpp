// The fast engine against the independent brute-force oracle (src/oracle/brute_force_engine.hpp,
// which shares no physics code with the engine): event by event, the same collision (the pair
// exactly, the absolute time to a tolerance), and at the end of every segment the same state
// (positions and velocities modulo the Lees-Edwards images, y and z boundary crossings exactly,
// the energy lost), over sheared and unsheared, elastic and inelastic runs (constant alpha, TC,
// velocity-dependent) that cross several strain wraps and time rebases of the engine.
//
// Why segments. The two programs round differently (the oracle works in unfolded coordinates
// with an unbounded offset and absolute time; the engine wraps, rebases and uses another form of
// the root), and hard-sphere dynamics amplify a difference by a large factor per collision per
// sphere. Left alone, the two trajectories part after some tens of collisions per sphere however
// correct both are. So the oracle is restarted from the engine's state every kSegment collisions
// per sphere and then runs on its own; every collision of the run is checked by exactly one
// oracle segment, and a wrong root, image, impulse, rule or wrap shows up as an O(1) difference
// or another pair (as the missed collisions this test found did: see docs/README.md).
//
// Tolerances. A segment starts from the same state to the last bit; the two then differ by
// round-off, a few ulp of the coordinates (~1e-15 .. 1e-14), amplified by the dynamics. Measured
// largest differences over all the runs below, against collisions per sphere per segment:
//   2: time 1e-12, position 7e-12, velocity 3e-10;  4: 1e-11, 1e-10, 3e-9;  8: 1e-9, 3e-8, 7e-7.
// In the dilute runs (n = 0.05) a collision amplifies more (by about the mean free path over sigma)
// and segments are 1 collision per sphere (measured: 8e-12, 5e-11, 5e-10).
// With kSegment = 2, times must agree to 1e-9 relative (max(1, t): runs that cool reach large t),
// positions to 1e-8 and velocities to 1e-8 of the velocity scale (rms speed + |a| L): one and a
// half to three decades above round-off, and many decades below what a physics error gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "oracle/brute_force_engine.hpp"
#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

constexpr int kSegment = 2;         // collisions per sphere per oracle segment
constexpr double kTimeTol = 1e-9;   // relative to max(1, t)
constexpr double kStateTol = 1e-8;  // positions; velocities relative to the velocity scale

struct Summary {
  int events = 0;
  int wraps = 0;               // strain wraps of the engine (from the strain change)
  std::uint64_t rebuilds = 0;  // engine rebuilds: wraps + rebases
  std::uint64_t rebases() const { return rebuilds - static_cast<std::uint64_t>(wraps); }
  double max_dt = 0, max_dr = 0, max_dv = 0, max_dw = 0;
};

// Strain wraps (reduced strain passing +-1/2) between strains g0 and g1 (unreduced).
int wraps_between(double g0, double g1) {
  return static_cast<int>(std::fabs(std::floor(g1 + 0.5) - std::floor(g0 + 0.5)));
}

// The oracle's own description of the grain model (only the parameters are shared).
inline oracle::Roughness roughness_of(const SmoothSpheres&) {
  return {};
}
inline oracle::Roughness roughness_of(const SmoothDisks&) {
  return {};
}
inline oracle::Roughness roughness_of(const RoughSpheres& m) {
  return {true, m.beta, m.inertia_q};
}

// Shells = true: the neighbour-shell engine (src/engine/neighbour_shells.hpp).
template <class Rule, class Model = SmoothSpheres, bool Shells = false>
Summary compare_with_oracle(const SystemState& s0, const Rule& rule, int events,
                            const EngineOptions& opt, int per_sphere = kSegment,
                            const Model& model = {}) {
  Summary sum;
  const int segment = per_sphere * static_cast<int>(s0.size()) / 2;
  EventEngine<Rule, Model, Shells> fast(s0, rule, model, opt);
  const oracle::Restitution restitution = oracle::restitution_of(rule);
  const std::size_t n = s0.size();
  while (sum.events < events) {
    const SystemState start = fast.state();
    std::vector<std::uint64_t> base(n);
    for (std::size_t i = 0; i < n; ++i) base[i] = fast.collision_count(static_cast<int>(i));
    const std::uint64_t rebuilds0 = fast.stats().rebuilds;
    const double loss0 = fast.accumulators().energy_loss;
    oracle::BruteForceOracle slow(start, restitution, opt.sigma, roughness_of(model),
                                  model_dimension<Model>);
    for (int k = 0; k < segment && sum.events < events; ++k, ++sum.events) {
      oracle::Collision c;
      EXPECT_TRUE(slow.next_collision(c)) << "event " << sum.events;
      if (::testing::Test::HasFailure()) return sum;
      // (A time limit well past the oracle's collision, so that an engine that misses it stops.)
      EXPECT_EQ(fast.run(fast.collisions() + 1, c.time + 10 * (1 + std::fabs(c.time))),
                StopReason::kCollisions);
      const double dt = std::fabs(fast.time() - c.time);
      sum.max_dt = std::max(sum.max_dt, dt);
      EXPECT_LT(dt, kTimeTol * std::max(1.0, std::fabs(c.time)))
          << "event " << sum.events << ": engine t = " << fast.time() << ", oracle t = " << c.time
          << " (pair " << c.i << "," << c.j << ")";
      // The pair, exactly: every sphere's collision counter agrees with the oracle's, so the
      // engine's collision moved the counters of c.i and c.j and of no other sphere.
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(fast.collision_count(static_cast<int>(i)) - base[i], slow.count(i))
            << "event " << sum.events << ", sphere " << i << " (oracle pair " << c.i << "," << c.j
            << ")";
      }
      if (::testing::Test::HasFailure()) return sum;
    }
    // The whole state at the end of the segment, modulo the periodic images.
    const SystemState end = fast.state();
    EXPECT_NEAR(end.time, slow.time(), kTimeTol * std::max(1.0, std::fabs(end.time)));
    const double vscale = std::sqrt(2 * slow.kinetic_energy() / static_cast<double>(n)) +
                          std::fabs(end.shear_rate) * end.L;
    for (std::size_t i = 0; i < n; ++i) {
      const oracle::ImageDifference d = oracle::difference_modulo_images(
          slow.position(i), slow.velocity(i), end.r[i], end.v[i], slow.box(), slow.time());
      sum.max_dr = std::max(sum.max_dr, norm(d.dr));
      sum.max_dv = std::max(sum.max_dv, norm(d.dv));
      EXPECT_LT(norm(d.dr), kStateTol) << "sphere " << i << " at event " << sum.events;
      EXPECT_LT(norm(d.dv), kStateTol * vscale) << "sphere " << i << " at event " << sum.events;
      if constexpr (Model::kRough) {
        // Spins: the same scale as velocities over sigma (|w| ~ sqrt(T / I)).
        const double dw = norm(slow.spin(i) - end.omega[i]);
        sum.max_dw = std::max(sum.max_dw, dw);
        EXPECT_LT(dw, kStateTol * vscale / std::sqrt(slow.inertia()))
            << "spin of sphere " << i << " at event " << sum.events;
      }
      EXPECT_EQ(d.ny, end.image[i][1] - start.image[i][1]) << "sphere " << i;
      EXPECT_EQ(d.nz, end.image[i][2] - start.image[i][2]) << "sphere " << i;
      if constexpr (model_dimension<Model> == 2) {  // disks: exactly in the plane, always
        EXPECT_EQ(end.r[i].z, 0.0) << "disk " << i;
        EXPECT_EQ(end.v[i].z, 0.0) << "disk " << i;
        EXPECT_EQ(end.image[i][2], 0) << "disk " << i;
      }
    }
    const double loss = fast.accumulators().energy_loss - loss0;
    EXPECT_NEAR(loss, slow.energy_loss(), kStateTol * std::max(1.0, slow.energy_loss()));
    sum.wraps +=
        wraps_between(start.strain, start.strain + s0.shear_rate * (end.time - start.time));
    sum.rebuilds += fast.stats().rebuilds - rebuilds0;
    if (::testing::Test::HasFailure()) return sum;
  }
  std::printf(
      "events %d, wraps %d, rebuilds %llu, max |dt| %.2e, |dr| %.2e, |dv| %.2e, |dw| %.2e\n",
      sum.events, sum.wraps, static_cast<unsigned long long>(sum.rebuilds), sum.max_dt, sum.max_dr,
      sum.max_dv, sum.max_dw);
  return sum;
}

EngineOptions rebasing(std::uint64_t every) {
  EngineOptions opt;
  opt.rebase_every_collisions = every;
  return opt;
}

// N = 108 at n = 0.25 (L = 7.56) or N = 32 at n = 0.2-0.3 (L = 4.7-5.4): the O(27 N^2) oracle
// does a few thousand events in seconds. The engine rebases time every `every` collisions after
// its last rebuild; under shear a = 1 it also wraps the strain every unit of time. Each run
// asserts the rebuilds it must have crossed (wraps, and rebases between them).
TEST(Oracle, ElasticUnsheared) {
  const Summary s = compare_with_oracle(testing::melted_fluid(108, 0.25, 0.0, 11),
                                        ConstantAlpha{1.0}, 3000, rebasing(700));
  EXPECT_EQ(s.wraps, 0);
  EXPECT_GE(s.rebases(), 4u);
}
TEST(Oracle, InelasticUnsheared) {
  const Summary s = compare_with_oracle(testing::melted_fluid(32, 0.3, 0.0, 12), ConstantAlpha{0.8},
                                        4000, rebasing(500));
  EXPECT_GE(s.rebases(), 7u);
}
TEST(Oracle, ElasticSheared) {
  const Summary s = compare_with_oracle(testing::melted_fluid(108, 0.25, 1.0, 13),
                                        ConstantAlpha{1.0}, 3000, rebasing(150));
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, InelasticSheared) {
  const Summary s = compare_with_oracle(testing::melted_fluid(32, 0.3, 1.0, 14), ConstantAlpha{0.7},
                                        5000, rebasing(30));
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, StrongShearManyWraps) {
  const Summary s = compare_with_oracle(testing::melted_fluid(32, 0.2, 4.0, 19), ConstantAlpha{0.9},
                                        4000, rebasing(20));
  EXPECT_GE(s.wraps, 10);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, TcModelShearedDense) {
  const Summary s = compare_with_oracle(testing::melted_fluid(108, 0.6, 1.0, 15),
                                        TCModel{0.6, 0.01}, 3000, rebasing(200));
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, VelocityDependentSheared) {
  const Summary s =
      compare_with_oracle(testing::melted_fluid(32, 0.3, 1.0, 20),
                          VelocityDependentAlpha{0.6, 1.0, 0.2, 0.05}, 4000, rebasing(30));
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
// Dilute boxes: flights comparable to L/2, where the engine once tested the wrong image after
// cell crossings (see docs/README.md); before that fix these failed at the first collisions.
TEST(Oracle, DiluteElasticUnsheared) {
  const Summary s = compare_with_oracle(testing::melted_fluid(108, 0.05, 0.0, 21),
                                        ConstantAlpha{1.0}, 2000, rebasing(500), 1);
  EXPECT_GE(s.rebases(), 3u);
}
TEST(Oracle, DiluteInelasticSheared) {
  const Summary s = compare_with_oracle(testing::melted_fluid(32, 0.05, 0.5, 22),
                                        ConstantAlpha{0.9}, 3000, rebasing(40), 1);
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
// The engine renumbers spheres in cell order at rebuilds (by default only for large N): the
// public ids and the collisions must not change.
TEST(Oracle, RenumberedSheared) {
  EngineOptions opt = rebasing(150);
  opt.renumber = 1;
  const Summary s =
      compare_with_oracle(testing::melted_fluid(108, 0.25, 1.0, 17), ConstantAlpha{0.8}, 3000, opt);
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}

// Rough spheres (docs/rough-spheres.md): the oracle's own rough collision rule (written from the
// contact-point velocities and the torques), spins compared at every segment's end. Spins start
// from a Maxwell distribution at T_rot = 1 (and 0.3 for the sheared run).
SystemState with_spins(SystemState s, double T_rot, double q, std::uint64_t seed) {
  maxwell_spins(s, T_rot, q / 4.0, seed);
  return s;
}
TEST(Oracle, RoughInelasticUnsheared) {
  const Summary s = compare_with_oracle(
      with_spins(testing::melted_fluid(32, 0.3, 0.0, 31), 1.0, 0.4, 1), ConstantAlpha{0.8}, 4000,
      rebasing(500), kSegment, RoughSpheres{0.3, 0.4});
  EXPECT_GE(s.rebases(), 7u);
  EXPECT_GT(s.max_dw, 0.0);
}
TEST(Oracle, RoughElasticSheared) {
  const Summary s = compare_with_oracle(
      with_spins(testing::melted_fluid(108, 0.25, 1.0, 32), 0.3, 0.4, 2), ConstantAlpha{1.0}, 3000,
      rebasing(150), kSegment, RoughSpheres{1.0, 0.4});
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, RoughTcShearedOtherInertia) {
  EngineOptions opt = rebasing(30);
  opt.renumber = 1;
  const Summary s =
      compare_with_oracle(with_spins(testing::melted_fluid(32, 0.3, 1.0, 33), 1.0, 0.25, 3),
                          TCModel{0.7, 0.01}, 4000, opt, kSegment, RoughSpheres{-0.4, 0.25});
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, RoughDiluteSheared) {
  const Summary s =
      compare_with_oracle(with_spins(testing::melted_fluid(32, 0.05, 0.5, 34), 1.0, 0.4, 4),
                          ConstantAlpha{0.9}, 3000, rebasing(40), 1, RoughSpheres{0.6, 0.4});
  EXPECT_GE(s.wraps, 2);
}

// The neighbour-shell engine (docs/engine.md), the same checks: dense and moderately dense
// boxes (N = 108 at n = 0.5-0.6, L = 5.7-6; N = 256 at n = 0.85, L = 6.7: 4 or more cells of
// sigma + skin per axis), sheared and unsheared, elastic and inelastic, across rebuilds, with
// shells that end by leaving the ball and (under shear) by their strain span.
template <class Rule, class Model = SmoothSpheres>
Summary with_shells(const SystemState& s0, const Rule& rule, int events, EngineOptions opt,
                    double skin = 0.3, double span = 0.1, const Model& model = {}) {
  opt.shell_skin = skin;
  opt.shell_strain_span = span;
  return compare_with_oracle<Rule, Model, true>(s0, rule, events, opt, kSegment, model);
}
TEST(Oracle, ShellsElasticUnshearedDense) {
  const Summary s = with_shells(testing::melted_fluid(256, 0.85, 0.0, 51), ConstantAlpha{1.0}, 3000,
                                rebasing(1000));
  EXPECT_EQ(s.wraps, 0);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, ShellsInelasticUnshearedSmallSkin) {
  const Summary s = with_shells(testing::melted_fluid(108, 0.6, 0.0, 52), ConstantAlpha{0.8}, 4000,
                                rebasing(500), 0.1);
  EXPECT_GE(s.rebases(), 4u);
}
TEST(Oracle, ShellsElasticSheared) {
  const Summary s = with_shells(testing::melted_fluid(108, 0.5, 1.0, 53), ConstantAlpha{1.0}, 3000,
                                rebasing(150));
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, ShellsInelasticShearedDenseLongSpan) {
  const Summary s = with_shells(testing::melted_fluid(256, 0.85, 1.0, 54), ConstantAlpha{0.7}, 5000,
                                rebasing(400), 0.2, 1.0);
  EXPECT_GE(s.wraps, 1);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, ShellsTcStrongShearRenumbered) {
  EngineOptions opt = rebasing(100);
  opt.renumber = 1;
  const Summary s = with_shells(testing::melted_fluid(108, 0.5, 3.0, 55), TCModel{0.6, 0.01}, 4000,
                                opt, 0.3, 0.5);
  EXPECT_GE(s.wraps, 4);
}
TEST(Oracle, ShellsRoughSheared) {
  const Summary s =
      with_shells(with_spins(testing::melted_fluid(108, 0.5, 1.0, 56), 1.0, 0.4, 5),
                  ConstantAlpha{0.8}, 3000, rebasing(150), 0.3, 0.1, RoughSpheres{0.3, 0.4});
  EXPECT_GE(s.wraps, 2);
}

}  // namespace
}  // namespace granshear

namespace granshear {
namespace {

// Hard disks (d = 2, docs/two-dimensions.md): the engine's disk model (a grid without z axis)
// against the oracle's own 2-D physics (9 images per pair, no z), sheared and unsheared, elastic
// and inelastic, from hexagonal and square starts. N = 64 or 100 at area fractions 0.2-0.55
// (n = 0.25-0.7): L = 9.5-16, 7-13 cells per side. The dense runs (many collisions per sphere
// per unit time) cross rebases; the sheared ones several strain wraps.
TEST(Oracle, DisksElasticUnsheared) {
  const Summary s =
      compare_with_oracle(testing::melted_disks(100, 0.5, 0.0, 41), ConstantAlpha{1.0}, 3000,
                          rebasing(700), kSegment, SmoothDisks{});
  EXPECT_EQ(s.wraps, 0);
  EXPECT_GE(s.rebases(), 3u);
}
TEST(Oracle, DisksInelasticUnshearedSquare) {
  const Summary s =
      compare_with_oracle(testing::melted_disks(64, 0.4, 0.0, 42, 20, true), ConstantAlpha{0.8},
                          3000, rebasing(500), kSegment, SmoothDisks{});
  EXPECT_GE(s.rebases(), 4u);
}
TEST(Oracle, DisksElasticSheared) {
  const Summary s =
      compare_with_oracle(testing::melted_disks(100, 0.5, 1.0, 43), ConstantAlpha{1.0}, 3000,
                          rebasing(150), kSegment, SmoothDisks{});
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, DisksInelasticSheared) {
  const Summary s = compare_with_oracle(testing::melted_disks(64, 0.7, 1.0, 44), ConstantAlpha{0.7},
                                        4000, rebasing(30), kSegment, SmoothDisks{});
  EXPECT_GE(s.wraps, 2);
  EXPECT_GE(s.rebases(), 2u);
}
TEST(Oracle, DisksTcShearedRenumbered) {
  EngineOptions opt = rebasing(40);
  opt.renumber = 1;
  const Summary s = compare_with_oracle(testing::melted_disks(64, 0.5, 2.0, 45), TCModel{0.6, 0.01},
                                        4000, opt, kSegment, SmoothDisks{});
  EXPECT_GE(s.wraps, 4);
}
TEST(Oracle, DisksDiluteInelasticSheared) {
  const Summary s = compare_with_oracle(testing::melted_disks(64, 0.1, 0.5, 46), ConstantAlpha{0.9},
                                        2000, rebasing(40), 1, SmoothDisks{});
  EXPECT_GE(s.wraps, 1);
}

}  // namespace
}  // namespace granshear
