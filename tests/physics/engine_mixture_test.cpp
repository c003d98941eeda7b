// Physics of the mixture engine (docs/mixtures.md section 4):
// - Lubachevsky-Stillinger growth reaches packing fraction 0.5 without an overlap (every pair
//   checked), and a compression that cannot finish within its collision budget says so.
// - The pressure of an elastic binary mixture agrees with the BMCSL equation of state at two
//   packing fractions.
// - The homogeneous cooling state of an inelastic binary mixture breaks equipartition with the
//   temperature ratio T_1/T_2 of Garzo & Dufty (1999) for two mass ratios.
// Tolerances are k = 4 standard errors of the run's own block means (the blocks are long
// compared with the correlation time, so their means are independent), plus the stated
// accuracy of the theory where it is an approximation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "engine/event_engine.hpp"
#include "engine/mixture_state.hpp"
#include "io/checkpoint_file.hpp"
#include "rules/constant_alpha.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "support/block_statistics.hpp"
#include "theory/mixture_theory.hpp"

namespace granshear {
namespace {

using MixEngine = EventEngine<ConstantAlpha, Mixture>;

// n1 spheres of (d1, m1), species 0, and n2 of (d2, m2), species 1.
struct Binary {
  std::vector<double> d, m;
  std::vector<std::int32_t> species;
};
Binary binary(int n1, double d1, double m1, int n2, double d2, double m2) {
  Binary b;
  for (int i = 0; i < n1 + n2; ++i) {
    const bool first = i < n1;
    b.d.push_back(first ? d1 : d2);
    b.m.push_back(first ? m1 : m2);
    b.species.push_back(first ? 0 : 1);
  }
  return b;
}

using testing::mean_and_error;
using testing::MeanError;

TEST(MixtureGrowth, ReachesHalfPackingWithoutOverlap) {
  // 400 + 400 spheres, size ratio 0.6, masses ~ d^3.
  const Binary b = binary(400, 1.0, 1.0, 400, 0.6, 0.216);
  GrowthReport rep;
  GrowthOptions opt;
  opt.seed = 7;
  const SystemState s = compressed_mixture(b.d, b.m, b.species, 0.5, opt, &rep);
  std::printf("packing %.12f after %llu collisions, %d stages, min gap ratio %.15f\n",
              packing_fraction(s), static_cast<unsigned long long>(rep.collisions), rep.stages,
              min_gap_ratio(s));
  EXPECT_NEAR(packing_fraction(s), 0.5, 1e-12);
  // Every pair: distance / contact distance. A missed or wrong collision overlaps by a finite
  // fraction; contacts at the end differ from touching only by round-off (~1e-15).
  EXPECT_GE(min_gap_ratio(s), 1.0 - 1e-12);
  EXPECT_GT(rep.stages, 10);
  // The state runs on as an ordinary mixture without overlaps appearing.
  MixEngine e(s, ConstantAlpha{1.0}, Mixture{});
  e.run(20 * s.size());
  EXPECT_GE(min_gap_ratio(e.state()), 1.0 - 1e-12);
}

// The engine's own bookkeeping of the sizes: a run continued from an engine image (also through
// the checkpoint's sections), and a run
// that renumbers the spheres in cell order at every rebuild, are bit for bit the straight run
// (positions, velocities and diameters), with and without growth.
void expect_same_state(const SystemState& a, const SystemState& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.collisions, b.collisions);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.r[i], b.r[i]) << i;
    EXPECT_EQ(a.v[i], b.v[i]) << i;
    EXPECT_EQ(a.diameter[i], b.diameter[i]) << i;
    EXPECT_EQ(a.mass[i], b.mass[i]) << i;
    EXPECT_EQ(a.species[i], b.species[i]) << i;
    if (::testing::Test::HasFailure()) return;
  }
}
void image_and_renumber_case(double growth) {
  const Binary b = binary(250, 1.0, 1.0, 250, 0.7, 0.343);
  GrowthOptions opt;
  opt.seed = 3;
  SystemState s = compressed_mixture(b.d, b.m, b.species, 0.3, opt);
  s.shear_rate = 0.5;  // sheared: strain wraps rebuild the grid
  for (std::size_t i = 0; i < s.size(); ++i) s.v[i].x += s.shear_rate * s.r[i].y;
  Mixture model;
  model.growth = growth;
  model.grid_diameter = 1.1;
  EngineOptions o;
  o.rebase_every_collisions = 3000;
  o.renumber = 0;
  const std::uint64_t total = 20000;
  MixEngine straight(s, ConstantAlpha{0.8}, model, o);
  straight.run(total);
  MixEngine first(s, ConstantAlpha{0.8}, model, o);
  first.run(total / 2 + 17);
  MixEngine second(first.image(), ConstantAlpha{0.8}, model, o);
  second.run(total);
  expect_same_state(straight.state(), second.state());
  // The same through a checkpoint file image (simulation/engine_checkpoint.hpp).
  io::CheckpointBuilder cb;
  simulation::put_engine_image(cb, first.image());
  const io::CheckpointReader cr = io::CheckpointReader::from_bytes(cb.bytes(), "test");
  MixEngine third(simulation::get_engine_image(cr, "test"), ConstantAlpha{0.8}, model, o);
  third.run(total);
  expect_same_state(straight.state(), third.state());
  EngineOptions r = o;
  r.renumber = 1;
  MixEngine renumbered(s, ConstantAlpha{0.8}, model, r);
  renumbered.run(total);
  EXPECT_GT(renumbered.stats().rebuilds, 3u);
  expect_same_state(straight.state(), renumbered.state());
}
TEST(MixtureEngine, ImageAndRenumberingKeepTheTrajectory) {
  image_and_renumber_case(0.0);
}
TEST(MixtureEngine, ImageAndRenumberingKeepTheGrowingTrajectory) {
  image_and_renumber_case(0.01);
}

TEST(MixtureGrowth, JammedCompressionSaysSo) {
  const Binary b = binary(100, 1.0, 1.0, 100, 0.8, 0.512);
  GrowthOptions opt;
  opt.max_collisions_per_sphere = 5;  // far too few to reach 0.5
  try {
    compressed_mixture(b.d, b.m, b.species, 0.5, opt);
    FAIL() << "expected the growth to stop";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("was not reached"), std::string::npos) << e.what();
  }
}

// Pressure: Z = P / (n T) = 1 + tr(virial) / tr(kinetic) over a window (both sums are exact
// running sums of the engine: the kinetic one is sum m_i V_i V_i^T dt, the virial one
// sum r_ij (x) dp_i), in 20 blocks. BMCSL itself is within 0.3 % of simulations of binary
// mixtures at size ratio 0.6 for packing fractions up to 0.4 (its error grows as phi^3 ... at
// phi = 0.5 it is about 1 %), and the finite-N correction at N = 1000 is below 0.1 %: the
// tolerance is 4 standard errors plus 0.5 % of Z.
// Z = 1 + virial / kinetic (both traces of the run's accumulators) in 20 blocks of 20 collisions
// per grain, after 50 per grain of equilibration.
std::vector<double> compressibility_blocks(MixEngine& e, std::uint64_t n) {
  e.run(e.collisions() + 50 * n);
  std::vector<double> z;
  Accumulators prev = e.accumulators();
  for (int blk = 0; blk < 20; ++blk) {
    e.run(e.collisions() + 20 * n);
    const Accumulators now = e.accumulators();
    const Accumulators w = now - prev;
    prev = now;
    z.push_back(1.0 + w.virial.trace() / w.kinetic.trace());
  }
  return z;
}

void pressure_case(double packing, std::uint64_t seed) {
  const int n1 = 500, n2 = 500;
  const double d2 = 0.6;
  const Binary b = binary(n1, 1.0, 1.0, n2, d2, d2 * d2 * d2);
  GrowthOptions opt;
  opt.seed = seed;
  SystemState s = compressed_mixture(b.d, b.m, b.species, packing, opt);
  MixEngine e(s, ConstantAlpha{1.0}, Mixture{});
  const std::uint64_t n = s.size();
  const std::vector<double> z = compressibility_blocks(e, n);
  const double V = s.L * s.L * s.L;
  const std::vector<theory::MixtureSpecies> sp{{n1 / V, 1.0, 1.0}, {n2 / V, d2, d2 * d2 * d2}};
  const double z_th = theory::bmcsl_compressibility(sp);
  const MeanError m = mean_and_error(z);
  std::printf("phi %.2f: Z = %.4f +- %.4f, BMCSL %.4f (CS for one size at this phi: %.4f)\n",
              packing, m.mean, m.error, z_th,
              (1 + packing + packing * packing - std::pow(packing, 3)) / std::pow(1 - packing, 3));
  EXPECT_NEAR(m.mean, z_th, 4 * m.error + 0.005 * z_th);
}
TEST(MixturePressure, BmcslAtPacking02) {
  pressure_case(0.2, 11);
}
TEST(MixturePressure, BmcslAtPacking04) {
  pressure_case(0.4, 12);
}

// A continuous distribution: 1000 diameters uniform in [0.6, 1], m = d^3, at phi = 0.35; BMCSL
// with the moments of the drawn diameters (each grain its own species, n_i = 1 / V).
// Tolerance as above.
TEST(MixturePressure, BmcslContinuousAtPacking035) {
  std::vector<double> d, m;
  Rng rng(41);
  for (int i = 0; i < 1000; ++i) {
    d.push_back(0.6 + 0.4 * rng.uniform());
    m.push_back(d.back() * d.back() * d.back());
  }
  GrowthOptions opt;
  opt.seed = 13;
  SystemState s = compressed_mixture(d, m, {}, 0.35, opt);
  MixEngine e(s, ConstantAlpha{1.0}, Mixture{});
  const std::uint64_t n = s.size();
  const std::vector<double> z = compressibility_blocks(e, n);
  const double V = s.L * s.L * s.L;
  std::vector<theory::MixtureSpecies> sp;
  for (std::size_t i = 0; i < d.size(); ++i) sp.push_back({1.0 / V, d[i], m[i]});
  const double z_th = theory::bmcsl_compressibility(sp);
  const MeanError r = mean_and_error(z);
  std::printf("continuous, phi 0.35: Z = %.4f +- %.4f, BMCSL %.4f\n", r.mean, r.error, z_th);
  EXPECT_NEAR(r.mean, z_th, 4 * r.error + 0.005 * z_th);
}

// Homogeneous cooling: equal diameters, masses m_1 = r m_2, alpha = 0.9, packing 0.05. The
// temperatures T_s = sum_{i in s} m_i V_i^2 / (3 N_s) are sampled every collision per sphere
// after a transient of 20, and their ratio is averaged over 40 blocks of 20 samples. Velocities
// are rescaled by one common factor every 10 collisions per sphere (this keeps the ratio and
// keeps the clock from slowing as T falls). The Maxwellian approximation neglects the fourth
// cumulants, a_2 ~ 0.01 at alpha = 0.9, which change T_1/T_2 by less than 1 % (Montanero & Garzo,
// Granular Matter 4, 17 (2002), DSMC against this approximation); the tolerance is 4 standard
// errors plus 1 %. The test must tell the theory from equipartition: |ratio - 1| is required to
// exceed the tolerance three times over.
void cooling_case(double mass_ratio, std::uint64_t seed, double d2 = 1.0) {
  const int n1 = 250, n2 = 250;
  const double alpha = 0.9, packing = 0.05;
  const Binary b = binary(n1, 1.0, mass_ratio, n2, d2, 1.0);
  GrowthOptions opt;
  opt.seed = seed;
  SystemState s = compressed_mixture(b.d, b.m, b.species, packing, opt);
  const std::uint64_t n = s.size();
  std::vector<double> samples;
  int since_rescale = 0;
  auto engine = std::make_unique<MixEngine>(s, ConstantAlpha{alpha}, Mixture{});
  for (int k = 0; k < 820; ++k) {
    engine->run(engine->collisions() + n / 2);  // one collision per sphere
    SystemState st = engine->state();
    if (k >= 20) samples.push_back(species_temperature(st, 0) / species_temperature(st, 1));
    if (++since_rescale == 10) {
      since_rescale = 0;
      const double f = std::sqrt(1.0 / mixture_temperature(st));
      for (Vec3& v : st.v) v *= f;
      engine = std::make_unique<MixEngine>(st, ConstantAlpha{alpha}, Mixture{});
    }
  }
  std::vector<double> blocks;
  for (std::size_t k = 0; k < samples.size(); k += 20) {
    double sum = 0;
    for (std::size_t j = k; j < k + 20; ++j) sum += samples[j];
    blocks.push_back(sum / 20);
  }
  const MeanError m = mean_and_error(blocks);
  const double V = s.L * s.L * s.L;
  const std::vector<theory::MixtureSpecies> sp{{n1 / V, 1.0, mass_ratio}, {n2 / V, d2, 1.0}};
  const double r_th = theory::hcs_temperature_ratio(sp, alpha);
  const double tol = 4 * m.error + 0.01 * r_th;
  std::printf("m1/m2 = %.1f: T1/T2 = %.4f +- %.4f, Garzo-Dufty %.4f (tolerance %.4f)\n", mass_ratio,
              m.mean, m.error, r_th, tol);
  EXPECT_NEAR(m.mean, r_th, tol);
  EXPECT_GT(std::fabs(r_th - 1), 3 * tol)
      << "the test would not tell the theory from equipartition";
}
TEST(MixtureCooling, GarzoDuftyMassRatio4) {
  cooling_case(4.0, 21);
}
TEST(MixtureCooling, GarzoDuftyMassRatio10) {
  cooling_case(10.0, 22);
}
// Sizes too: diameters 1 and 0.5 with masses ~ d^3 (mass ratio 8): the contact distance and
// chi_ij of the unlike pairs enter the cooling rates.
TEST(MixtureCooling, GarzoDuftySizeRatioHalf) {
  cooling_case(8.0, 23, 0.5);
}

}  // namespace
}  // namespace granshear
