// Critical wavevector, critical size, critical alpha and growth rates (theory/stability.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "theory/linear_operator.hpp"
#include "theory/spectrum.hpp"
#include "theory/stability.hpp"

namespace th = granshear::theory;
using std::numbers::pi;
using th::Branch;

// The closed form (zero of p_n A_T(k) - p_T A_n(k), linear in k^2) and the zero crossing of the
// largest real eigenvalue of the longitudinal block, found by TOMS 748 to ~50 bits, are the same
// k_c. Tolerance 1e-10 relative: the root finder's tolerance (~1e-15) times the conditioning of the
// eigenvalue near a simple real root (order 1) leaves a wide margin.
TEST(TheoryStability, ClosedFormMatchesEigenvalueCrossing) {
  int finite = 0;
  for (double n : {0.02, 0.05, 0.1, 0.25}) {
    for (double alpha : {0.3, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99}) {
      SCOPED_TRACE("n = " + std::to_string(n) + " alpha = " + std::to_string(alpha));
      const th::LinearizedHydrodynamics op(n, 1.0, alpha);
      const double closed = th::critical_wavevector_closed_form(op);
      const double crossing = th::critical_wavevector_crossing(op);
      ASSERT_TRUE(std::isfinite(closed));
      ASSERT_GT(closed, 0.0);
      EXPECT_NEAR(crossing, closed, 1e-10 * closed);
      ++finite;
      // One real eigenvalue (the heat branch) crosses zero there: positive below, negative above.
      const th::Spectrum at = th::spectrum(op, closed);
      EXPECT_NEAR(at[Branch::heat].eigenvalue.real(), 0.0, 1e-12);
      EXPECT_EQ(at[Branch::heat].eigenvalue.imag(), 0.0);
      EXPECT_GT(th::spectrum(op, 0.99 * closed)[Branch::heat].eigenvalue.real(), 0.0);
      EXPECT_LT(th::spectrum(op, 1.01 * closed)[Branch::heat].eigenvalue.real(), 0.0);
      // ... and it is the only growing mode for k < k_c.
      const th::Spectrum below = th::spectrum(op, 0.5 * closed);
      for (th::Branch b : th::kAllBranches) {
        if (b != Branch::heat) {
          EXPECT_LT(below[b].eigenvalue.real(), 0.0);
        }
      }
      EXPECT_NEAR(th::instability_discriminant(op, closed), 0.0,
                  1e-12 * std::abs(th::instability_discriminant(op, 0.0)));
    }
  }
  EXPECT_EQ(finite, 32);
}

// Long waves: with T slaved to (n, u_z) by its fast relaxation at rate zeta0, the (n, u_z) pair
// sees an effective (negative) compressibility and lambda_heat = c k + O(k^2) with
//   c^2 = (p_n A_T(0) - p_T A_n(0)) / zeta0.
// At k = 1e-5 the O(k) relative correction is ~1e-5; tolerance 1e-3 relative.
TEST(TheoryStability, LongWaveGrowthIsLinearInK) {
  for (double alpha : {0.6, 0.7, 0.9}) {
    const th::LinearizedHydrodynamics op(0.25, 1.0, alpha);
    const double c =
        std::sqrt(th::instability_discriminant(op, 0.0) / op.coefficients().value.zeta0);
    const double k = 1e-5;
    EXPECT_NEAR(th::spectrum(op, k)[Branch::heat].eigenvalue.real(), c * k, 1e-3 * c * k);
  }
}

// Elastic spheres in equilibrium are stable at every k; so is the dense fluid at alpha = 0.7 (the
// density dependence of the viscous heating wins there).
TEST(TheoryStability, StableStates) {
  EXPECT_EQ(th::critical_wavevector_closed_form(th::LinearizedHydrodynamics(0.25, 1.0, 1.0)), 0.0);
  EXPECT_EQ(th::critical_wavevector_crossing(th::LinearizedHydrodynamics(0.25, 1.0, 1.0)), 0.0);
  EXPECT_EQ(th::critical_wavevector_closed_form(th::LinearizedHydrodynamics(0.6, 1.0, 0.7)), 0.0);
  EXPECT_EQ(th::critical_wavevector_crossing(th::LinearizedHydrodynamics(0.6, 1.0, 0.7)), 0.0);
  EXPECT_TRUE(std::isinf(th::critical_particle_number(0.6, 0.0)));
  EXPECT_TRUE(std::isnan(th::critical_alpha(0.6, 13500)));
}

// N_c = n (2 pi / k_c)^3, and alpha_c is where k_c(alpha) = 2 pi / L: there the growth rate at
// 2 pi / L changes sign (unstable below alpha_c). Tolerances: alpha_c from TOMS 748 to ~1e-15, so
// k_c(alpha_c) = 2 pi / L to 1e-9 relative; the growth rate is checked 1e-4 either side.
TEST(TheoryStability, CriticalSizeAndAlpha) {
  const double n = 0.25;
  for (double N : {500.0, 4000.0, 13500.0, 1e5}) {
    SCOPED_TRACE("N = " + std::to_string(N));
    const double L = std::cbrt(N / n);
    EXPECT_NEAR(th::box_length(n, N), L, 1e-12 * L);
    const double kbox = 2 * pi / L;
    const double ac = th::critical_alpha(n, N);
    ASSERT_TRUE(std::isfinite(ac));
    const double kc = th::critical_wavevector_closed_form(th::LinearizedHydrodynamics(n, 1.0, ac));
    EXPECT_NEAR(kc, kbox, 1e-9 * kbox);
    EXPECT_NEAR(th::critical_particle_number(n, kc), N, 1e-8 * N);
    EXPECT_GT(th::spectrum(th::LinearizedHydrodynamics(n, 1.0, ac - 1e-4), kbox).growth_rate(),
              0.0);
    EXPECT_LT(th::spectrum(th::LinearizedHydrodynamics(n, 1.0, ac + 1e-4), kbox).growth_rate(),
              0.0);
  }
  // Larger cells become unstable at weaker dissipation.
  EXPECT_LT(th::critical_alpha(n, 500), th::critical_alpha(n, 13500));
}

// The study's table (docs/model.md section 3), at n = 0.25: N = 500, alpha = 0.7 stable; N = 13500
// at alpha = 0.7 and 0.6 unstable; alpha = 0.9 stable. The linear theory must agree.
TEST(TheoryStability, StudyVerdicts) {
  EXPECT_FALSE(th::stability_summary(0.25, 0.7, 500).unstable);
  EXPECT_TRUE(th::stability_summary(0.25, 0.7, 13500).unstable);
  EXPECT_TRUE(th::stability_summary(0.25, 0.6, 13500).unstable);
  EXPECT_FALSE(th::stability_summary(0.25, 0.9, 13500).unstable);
}

// Summary: consistent fields, T-independent k_c, N_c, alpha_c; rates ~ sqrt(T). The values are
// those docs/theory.md quotes (1e-6 relative).
TEST(TheoryStability, SummaryAtStudyState) {
  const th::StabilitySummary s = th::stability_summary(0.25, 0.7, 13500);
  EXPECT_NEAR(s.k_c, 0.23781436, 1e-6 * 0.2378);
  EXPECT_NEAR(s.k_c_crossing, s.k_c, 1e-10 * s.k_c);
  EXPECT_NEAR(s.N_c, 0.25 * std::pow(2 * pi / s.k_c, 3), 1e-9 * s.N_c);
  EXPECT_NEAR(s.k_box, 2 * pi / std::cbrt(13500 / 0.25), 1e-14);
  EXPECT_NEAR(s.shear_rate, 0.82089825, 1e-7);
  EXPECT_NEAR(s.growth_rate, 0.028962232, 1e-8);
  const th::StabilitySummary hot = th::stability_summary(0.25, 0.7, 13500, 4.0);
  EXPECT_NEAR(hot.k_c, s.k_c, 1e-12);
  EXPECT_NEAR(hot.N_c, s.N_c, 1e-8 * s.N_c);
  EXPECT_NEAR(hot.alpha_c, s.alpha_c, 1e-12);
  EXPECT_NEAR(hot.shear_rate, 2 * s.shear_rate, 1e-13);
  EXPECT_NEAR(hot.growth_rate, 2 * s.growth_rate, 1e-13);
}

// The dispersion table: branches are continuous in k (no label swaps). With 401 points on
// [0, 1] the largest step of a smooth branch is ~ |d lambda/dk| dk ~ 0.01; at an exceptional point
// (two roots merging) the step is ~ sqrt(dk) ~ 0.05. A swap of labels would jump by the gap between
// branches, 0.2 or more here: tolerance 0.1.
TEST(TheoryStability, DispersionBranchesAreContinuous) {
  for (double alpha : {0.6, 0.7, 0.9}) {
    const th::LinearizedHydrodynamics op(0.25, 1.0, alpha);
    const auto table = th::dispersion(op, 1.0, 401);
    ASSERT_EQ(table.size(), 401u);
    EXPECT_EQ(table.front().k, 0.0);
    EXPECT_EQ(table.back().k, 1.0);
    for (std::size_t i = 1; i < table.size(); ++i) {
      for (th::Branch b : th::kAllBranches) {
        EXPECT_LT(std::abs(table[i][b].eigenvalue - table[i - 1][b].eigenvalue), 0.1)
            << th::branch_name(b) << " alpha = " << alpha << " k = " << table[i].k;
      }
    }
  }
}

// The (density, alpha) boundary for N = 13500 passes through the study's alpha_c at n = 0.25.
TEST(TheoryStability, StabilityBoundary) {
  const auto b = th::stability_boundary(13500, 0.05, 0.25, 5);
  ASSERT_EQ(b.size(), 5u);
  EXPECT_NEAR(b.back().density, 0.25, 1e-15);
  EXPECT_NEAR(b.back().alpha_c, th::critical_alpha(0.25, 13500), 1e-14);
}
