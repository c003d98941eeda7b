// The FCC Bragg amplitude (issue 15, point 4): 1 for the runs' starting lattice, ~1/sqrt(N) for a
// fluid, and the crystalline threshold between them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "observables/order_parameter.hpp"

namespace obs = granshear::observables;
using granshear::Snapshot;

namespace {

// The lattice of engine/initial_state.cpp (fcc_lattice): M cells per side, basis offset 0.25 b.
Snapshot fcc(int m, double density) {
  Snapshot s;
  const double n = 4.0 * m * m * m;
  s.L = std::cbrt(n / density);
  const double b = s.L / m;
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int ix = 0; ix < m; ++ix)
    for (int iy = 0; iy < m; ++iy)
      for (int iz = 0; iz < m; ++iz)
        for (const auto& e : basis)
          s.r.push_back({-0.5 * s.L + b * (ix + e[0] + 0.25), -0.5 * s.L + b * (iy + e[1] + 0.25),
                         -0.5 * s.L + b * (iz + e[2] + 0.25)});
  return s;
}

}  // namespace

TEST(ObservablesOrderParameter, PerfectLatticeIsOne) {
  const obs::BraggOrder o = obs::fcc_bragg_order(fcc(5, 1.2));
  EXPECT_EQ(o.N, 500u);
  EXPECT_EQ(o.cells, 5);
  for (double a : o.amplitudes) EXPECT_NEAR(a, 1.0, 1e-12);
  EXPECT_TRUE(o.crystalline);
  EXPECT_NEAR(o.fluid_level, 1 / std::sqrt(500.0), 1e-15);
  EXPECT_DOUBLE_EQ(o.threshold, 0.3);
}

// Thermal vibrations: Gaussian displacements of rms u per component lower the amplitude by the
// Debye-Waller factor exp(-G^2 u^2 / 2), |G|^2 = 3 (2 pi / b)^2; a sheared crystal offset as a
// whole keeps it (the modulus ignores a common phase).
TEST(ObservablesOrderParameter, DebyeWallerFactorAndTranslation) {
  Snapshot s = fcc(8, 1.0);
  const double b = s.L / 8, u = 0.05 * b;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, u);
  for (auto& r : s.r) r = {r.x + 0.3 + g(rng), r.y - 0.1 + g(rng), r.z + g(rng)};
  const double G2 = 3 * std::pow(2 * M_PI / b, 2);
  const obs::BraggOrder o = obs::fcc_bragg_order(s);
  for (double a : o.amplitudes) EXPECT_NEAR(a, std::exp(-G2 * u * u / 2), 0.02);
  EXPECT_TRUE(o.crystalline);
}

// Uniformly random positions (an ideal fluid): each amplitude is Rayleigh with rms 1/sqrt(N),
// far below the threshold of 5 noise levels.
TEST(ObservablesOrderParameter, FluidIsNoise) {
  Snapshot s = fcc(15, 0.25);  // N = 13500 for the box; positions then randomised
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> x(-s.L / 2, s.L / 2);
  for (auto& r : s.r) r = {x(rng), x(rng), x(rng)};
  const obs::BraggOrder o = obs::fcc_bragg_order(s);
  EXPECT_FALSE(o.crystalline);
  EXPECT_LT(o.amplitude, 4 * o.fluid_level);
  EXPECT_GT(o.amplitude, 0.05 * o.fluid_level);
  EXPECT_DOUBLE_EQ(o.threshold, 0.3);  // 5 / sqrt(13500) = 0.043 < 0.3
}

TEST(ObservablesOrderParameter, SmallSystemThresholdIsFiveNoiseLevels) {
  const obs::BraggOrder o = obs::fcc_bragg_order(fcc(2, 0.5));  // N = 32
  EXPECT_DOUBLE_EQ(o.threshold, 5 / std::sqrt(32.0));
}

TEST(ObservablesOrderParameter, RejectsEmpty) {
  EXPECT_THROW(obs::fcc_bragg_order(Snapshot{}), std::invalid_argument);
}
