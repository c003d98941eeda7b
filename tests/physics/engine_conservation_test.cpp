// Conservation laws and the exact energy bookkeeping of a sheared inelastic run.
#include <gtest/gtest.h>

#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

TEST(Conservation, ElasticEnergyDriftAndMomentum) {
  // Each elastic collision conserves energy to ~1e-16 relative; errors random-walk, so 1e6
  // collisions should stay orders of magnitude below the 1e-10 bound.
  for (double density : {0.25, 0.85}) {
    const SystemState s0 = testing::melted_fluid(500, density, 0.0, 31, 0);
    EventEngine<ConstantAlpha> e(s0, ConstantAlpha{1.0});
    const double e0 = testing::peculiar_energy(s0);
    e.run(1000000);
    const SystemState s1 = e.state();
    EXPECT_LT(std::fabs(testing::peculiar_energy(s1) - e0) / e0, 1e-10) << "n = " << density;
    EXPECT_LT(norm(testing::total_momentum(s1)), 1e-10) << "n = " << density;
  }
}

TEST(Conservation, ShearedMomentum) {
  // Under shear P_y and P_z are conserved, and so is sum V_x = sum (v_x - a y) (its rate is -a
  // P_y).
  const SystemState s0 = testing::melted_fluid(500, 0.25, 1.0, 32, 2);
  EventEngine<ConstantAlpha> e(s0, ConstantAlpha{0.7});
  e.run(s0.collisions + 500000);
  const SystemState s1 = e.state();
  double pvx = 0, py = 0, pz = 0;
  for (std::size_t i = 0; i < s1.size(); ++i) {
    pvx += s1.v[i].x - s1.shear_rate * s1.r[i].y;
    py += s1.v[i].y;
    pz += s1.v[i].z;
  }
  EXPECT_NEAR(pvx, 0.0, 1e-9);
  EXPECT_NEAR(py, 0.0, 1e-9);
  EXPECT_NEAR(pz, 0.0, 1e-9);
}

TEST(Conservation, ShearEnergyBookkeepingIsExact) {
  // d/dt sum V^2/2 = -a sum V_x V_y in free flight, and a collision changes it by -loss -
  // a r_y dp_x: so E(t1) - E(t0) = -a (K_xy + W_xy) - sum(loss), with K the time integral of
  // sum V_x V_y and W the collisional virial. Only round-off separates the two sides.
  for (double alpha : {0.7, 1.0}) {
    const SystemState s0 = testing::melted_fluid(500, 0.25, 0.8, 33, 2);
    EventEngine<ConstantAlpha> e(s0, ConstantAlpha{alpha});
    e.run(s0.collisions + 10000);
    const SystemState sa = e.state();
    const Accumulators a0 = e.accumulators();
    e.run(s0.collisions + 510000);
    const SystemState sb = e.state();
    const Accumulators a1 = e.accumulators();
    const double de = testing::peculiar_energy(sb) - testing::peculiar_energy(sa);
    const double work = -0.8 * ((a1.kinetic.xy - a0.kinetic.xy) + (a1.virial.xy - a0.virial.xy));
    const double loss = a1.energy_loss - a0.energy_loss;
    EXPECT_NEAR(de, work - loss, 1e-8 * std::fabs(work)) << "alpha = " << alpha;
    EXPECT_GT(work, 0);  // shear heats
  }
}

}  // namespace
}  // namespace granshear
