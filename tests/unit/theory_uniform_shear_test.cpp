// The energy-balance shear rate of uniform shear flow (docs/model.md section 3).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "theory/enskog.hpp"
#include "theory/uniform_shear.hpp"

namespace th = granshear::theory;

// eta a^2 = (3/2) n zeta0 T at every state: the defining relation, so rounding only (1e-13).
TEST(TheoryUniformShear, SatisfiesEnergyBalance) {
  for (double n : {0.01, 0.25, 0.5, 1.0}) {
    for (double alpha : {0.1, 0.6, 0.7, 0.9, 0.99}) {
      for (double T : {0.5, 1.0, 3.0}) {
        const double a = th::energy_balance_shear_rate(n, T, alpha);
        const th::Coefficients c = th::enskog_coefficients(n, T, alpha);
        const double heating = c.eta * a * a;
        const double cooling = 1.5 * n * c.zeta0 * T;
        EXPECT_NEAR(heating, cooling, 1e-13 * cooling);
        EXPECT_GT(a, 0.0);
      }
    }
  }
}

// a ~ sqrt(T) (hard spheres have no energy scale); elastic spheres need no shear. Exact scaling up
// to rounding: 1e-14.
TEST(TheoryUniformShear, ScalesWithSqrtTemperature) {
  const double a1 = th::energy_balance_shear_rate(0.25, 1.0, 0.7);
  EXPECT_NEAR(th::energy_balance_shear_rate(0.25, 4.0, 0.7), 2.0 * a1, 1e-14);
  EXPECT_EQ(th::energy_balance_shear_rate(0.25, 1.0, 1.0), 0.0);
  EXPECT_NEAR(th::energy_balance_temperature(0.25, 0.5 * a1, 0.7), 0.25, 1e-14);
  EXPECT_THROW(th::energy_balance_temperature(0.25, 1.0, 1.0), std::invalid_argument);
}

// The study's rates at T = 1 (docs/theory.md). 1e-7 relative.
TEST(TheoryUniformShear, StudyValues) {
  EXPECT_NEAR(th::energy_balance_shear_rate(0.25, 1.0, 0.7), 0.82089825, 1e-7);
  EXPECT_NEAR(th::energy_balance_shear_rate(0.25, 1.0, 0.6), 0.92463207, 1e-7);
  EXPECT_NEAR(th::energy_balance_shear_rate(0.25, 1.0, 0.9), 0.49317537, 1e-7);
}
