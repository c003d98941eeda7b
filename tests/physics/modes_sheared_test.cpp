// Sheared, linearly stable granular fluid: the u_y -> u_x coupling of the mode dynamics against
// the theory's transient (lift-up) coupling, through the mode analysis of `granshear modes`
// (analysis/mode_analysis.hpp, docs/modes.md).
//
// System: N = 2048 at n = 0.25 (below the theory's critical size N_c ~ 4600 at alpha = 0.7: the
// steady state is linearly stable; the run's T is steady), alpha = 0.7, shear rate a = 0.8209
// (the Navier-Stokes energy balance at T = 1; the run settles at T ~ 0.77). k = 2 pi / L = 0.312
// along z, where a / (nu k^2) ~ 10: a strongly non-normal shear block.
//
// The theory (linear_operator.hpp) has d u_x/dt = -nu k^2 u_x - a u_y, d u_y/dt = -nu k^2 u_y.
// The -a u_y is the advection of the base flow (u . grad)(a y x_hat): kinematic, independent of
// any transport coefficient. So:
//  (1) Coupling. The measured generator of the shear block, K = log(C(t0 + t) C(t0)^-1) / t
//      (t0 = 3 mean free times, t = 1/(2 nu k^2)), has K_{ux,uy} = -a: sign and size of the
//      coupling, within 4 of this run's jackknife errors (~1.2 % of a: the check is at the 5 %
//      level); the kinematic origin of the term leaves no physical allowance to spend beyond
//      non-Markovian memory of the correlations at t0 (the generator of C_uy,uy changes by < 5 %
//      between t = 4 and 12 in an exploratory run).
//  (2) Time dependence. The part of the cross-correlation generated since t = 0,
//      R(t) = [C_xy(t) - C_xy(0) C_yy(t)/C_yy(0)] / C_yy(t), is exactly -a t in the theory (any
//      decay rate). Measured: negative at every lag from t0 to 1/(nu k^2) by more than 3 errors,
//      and its slope through the origin over that range within [0.6, 1.15] of -a. The allowance
//      below is physical and measured: the simulation's u_x and u_y decay at different rates
//      (generator K_xx ~ 0.8 K_yy, shear thinning of the u_x wave) and u_x feeds back on u_y
//      (K_yx ~ -0.003, 3 sigma), which the Navier-Stokes operator lacks; together they bend R(t)
//      to 0.83 +- 0.08 of -a t over this range in the exploratory run. 0.6 is > 4 sigma below
//      that at this length; 1.15 allows the statistics above.
// Length: 6000 time units after a 150-unit settling (T relaxes from 1 to 0.77 in ~30), sampled
// every 0.5: 1.4e7 collisions, about 20 s on one core.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis/mode_analysis.hpp"
#include "rules/constant_alpha.hpp"
#include "support/engine_fixtures.hpp"
#include "support/mode_recording.hpp"
#include "theory/uniform_shear.hpp"

namespace granshear {
namespace {

TEST(ModesSheared, LiftUpCouplingHasTheSignAndTimeDependenceOfTheTheory) {
  const std::int64_t N = 2048;
  const double n = 0.25, alpha = 0.7, dt = 0.5;
  const double a = theory::energy_balance_shear_rate(n, 1.0, alpha);
  const SystemState s0 = testing::melted_fluid(N, n, a, 20240902, 20);
  EventEngine<ConstantAlpha> engine(s0, ConstantAlpha{alpha});
  engine.run(std::numeric_limits<std::uint64_t>::max(), engine.time() + 150.0);
  const std::vector<analysis::ModeSeries> series =
      testing::record_modes(engine, 6000.0, dt, 1, {1}, alpha);
  const analysis::ModeAnalysis r = analysis::analyse_modes(series[0]);
  ASSERT_TRUE(r.window.ok);
  EXPECT_TRUE(r.window.stationary) << r.window.stationarity;
  ASSERT_EQ(r.modes.size(), 1u);
  const analysis::ModeResult& mr = r.modes[0];
  ASSERT_TRUE(mr.correlations) << mr.correlation_note;
  const double nuk2 = r.theory.nu * mr.k * mr.k;
  std::printf(
      "T = %.4f (theory steady T for this a: %.4f), a = %.5f, k = %.5f, nu k^2 = %.5f, "
      "a / (nu k^2) = %.2f\n",
      r.theory.T, r.theory.T_balance, a, mr.k, nuk2, a / nuk2);

  const analysis::GeneratorEstimate& g = mr.shear_generator;
  ASSERT_TRUE(g.ok) << g.note;
  // Row-major (ux, uy): K[0] = K_xx, K[1] = K_xy, K[2] = K_yx, K[3] = K_yy.
  std::printf(
      "generator (t0 = %.3g, t = %.3g): K_xx = %.5f +- %.5f, K_xy = %.5f +- %.5f, "
      "K_yx = %.5f +- %.5f, K_yy = %.5f +- %.5f; theory -nu k^2 = %.5f, -a = %.5f\n",
      g.t0, g.t, g.K[0].real(), g.K_err_re[0], g.K[1].real(), g.K_err_re[1], g.K[2].real(),
      g.K_err_re[2], g.K[3].real(), g.K_err_re[3], -nuk2, -a);
  ASSERT_LT(4 * g.K_err_re[1] / a, 0.10) << "the run does not resolve K_ux,uy";
  EXPECT_NEAR(g.K[1].real(), -a, 4 * g.K_err_re[1]);

  const analysis::LiftUpResponse& lu = mr.lift_up;
  ASSERT_TRUE(lu.ok) << lu.note;
  std::printf(
      "lift-up response: slope %.5f +- %.5f over t = %.3g .. %.3g (theory %.5f), ratio "
      "%.3f\n",
      lu.slope, lu.slope_error, lu.fit_first, lu.fit_last, lu.slope_theory,
      lu.slope / lu.slope_theory);
  int checked = 0;
  for (std::size_t l = 0; l < lu.t.size(); ++l) {
    if (lu.t[l] < lu.fit_first - 1e-9 || lu.t[l] > lu.fit_last + 1e-9) continue;
    EXPECT_LT(lu.R[l] + 3 * lu.R_error[l], 0.0)
        << "t = " << lu.t[l] << ": R = " << lu.R[l] << " +- " << lu.R_error[l];
    ++checked;
  }
  EXPECT_GE(checked, 10);
  const double ratio = lu.slope / lu.slope_theory;
  EXPECT_GT(ratio, 0.6);
  EXPECT_LT(ratio, 1.15);
}

}  // namespace
}  // namespace granshear
