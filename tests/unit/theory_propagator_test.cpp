// The propagator exp(M t) and the transient gains (theory/propagator.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/rk4.hpp"
#include "theory/linear_operator.hpp"
#include "theory/propagator.hpp"
#include "theory/spectrum.hpp"

namespace th = granshear::theory;
using th::Field;

namespace {

using granshear::testing::rk4;

}  // namespace

// exp(M t) x0 against RK4 integration of the linear ODE with h = 2e-3. RK4's global error is
// ~ t (h |M|)^4 / 120 |M|; with |M| <= 3 (k <= 1) and t <= 30 that is < 1e-9 relative to the
// solution's scale (x0 plus its largest transient); tolerance 1e-8.
TEST(TheoryPropagator, MatchesRungeKuttaIntegration) {
  th::Vector5c x0;
  x0 << th::Complex(0.01, 0.002), th::Complex(-0.02, 0.01), th::Complex(0.3, -0.1),
      th::Complex(0.5, 0.2), th::Complex(-0.1, 0.4);
  for (double alpha : {0.6, 0.7, 0.9}) {
    const th::LinearizedHydrodynamics op(0.25, 1.0, alpha);
    for (double k : {0.1, 0.1662, 0.3, 1.0}) {
      for (double t : {0.5, 5.0, 30.0}) {
        const th::Vector5c exact = th::propagator(op, k, t) * x0;
        const int steps = static_cast<int>(std::ceil(t / 2e-3));
        const th::Vector5c num = rk4(op.matrix(k), x0, t, steps);
        const double scale = std::max(x0.norm(), exact.norm());
        EXPECT_LT((exact - num).norm(), 1e-8 * scale)
            << "alpha = " << alpha << " k = " << k << " t = " << t;
      }
    }
  }
}

// Group property and identity at t = 0 (rounding: 1e-12).
TEST(TheoryPropagator, SemigroupProperty) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  const double k = 0.3;
  EXPECT_LT((th::propagator(op, k, 0.0) - th::Matrix5c::Identity()).norm(), 1e-15);
  const th::Matrix5c p = th::propagator(op, k, 3.0) * th::propagator(op, k, 4.5);
  EXPECT_LT((p - th::propagator(op, k, 7.5)).norm(), 1e-12 * th::propagator(op, k, 7.5).norm());
}

// On an eigenvector, exp(M t) v = e^{lambda t} v (1e-10 relative).
TEST(TheoryPropagator, ActsOnEigenvectorsByTheirEigenvalue) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  for (double k : {0.1662, 0.5}) {
    const th::Spectrum s = th::spectrum(op, k);
    const th::Matrix5c p = th::propagator(op, k, 2.0);
    for (const th::Mode& m : s.modes) {
      if (m.generalized) continue;
      const th::Vector5c expected = std::exp(m.eigenvalue * 2.0) * m.vector;
      EXPECT_LT((p * m.vector - expected).norm(), 1e-10 * m.vector.norm());
    }
  }
}

// The lift-up: u_x(t)/u_y(0) = -a t e^{-nu k^2 t}, largest at t = 1/(nu k^2) with |gain| a/(e nu
// k^2). Checked against the propagator element and a brute-force maximum over a fine grid of t
// (spacing 1e-4 t*, so the grid maximum is within ~1e-8 relative of the true one).
TEST(TheoryPropagator, LiftUpGain) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  const double k = 2 * std::numbers::pi / std::cbrt(13500 / 0.25);
  const th::TransientGain g = th::transient_gain(op, k);
  const double nuk2 = op.kinematic_viscosity() * k * k;
  EXPECT_NEAR(g.lift_up_time, 1.0 / nuk2, 1e-12 / nuk2);
  EXPECT_NEAR(g.lift_up_gain, op.shear_rate() / (std::numbers::e * nuk2), 1e-12 * g.lift_up_gain);
  double best = 0.0;
  for (int i = 1; i <= 30000; ++i) {
    const double t = 1e-4 * i / nuk2;
    const th::Complex pxy = th::propagator(op, k, t)(th::index(Field::ux), th::index(Field::uy));
    EXPECT_NEAR(pxy.real(), th::lift_up_response(op, k, t), 1e-12 * g.lift_up_gain);
    best = std::max(best, std::abs(pxy));
  }
  EXPECT_NEAR(best, g.lift_up_gain, 1e-7 * g.lift_up_gain);
  // This k is unstable at alpha = 0.7 (N = 13500 > N_c): the total gain is unbounded.
  EXPECT_FALSE(g.bounded);
  EXPECT_TRUE(std::isinf(g.max_gain));
}

// Where every mode decays (N = 500 at alpha = 0.7) the largest gain of any perturbation is finite;
// it is at least the u_y -> u_x gain (one element of the scaled propagator bounds its largest
// singular value from below) and agrees with a brute-force maximum of gain(t) on a grid
// (spacing 1e-3 in log t: the grid maximum is within ~1e-6 relative of the optimum; tolerance
// 1e-5).
TEST(TheoryPropagator, TransientGainWhereStable) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  const double k = 2 * std::numbers::pi / std::cbrt(500 / 0.25);
  const th::TransientGain g = th::transient_gain(op, k);
  ASSERT_TRUE(g.bounded);
  EXPECT_GE(g.max_gain, g.lift_up_gain * (1 - 1e-12));
  EXPECT_GT(g.max_gain, 1.0);
  double best = 1.0, best_t = 0.0;
  for (int i = 0; i <= 8000; ++i) {
    const double t = 1e-3 * std::pow(10.0, 1e-3 * i);
    const double gt = th::gain(op, k, t);
    if (gt > best) {
      best = gt;
      best_t = t;
    }
  }
  EXPECT_NEAR(g.max_gain, best, 1e-5 * best);
  EXPECT_NEAR(g.time_of_max, best_t, 0.01 * best_t);
  // The optimal initial perturbation reaches the maximum gain.
  const th::Vector5c y = th::scaled_propagator(op, k, g.time_of_max) * g.optimal_initial;
  EXPECT_NEAR(y.norm() / g.optimal_initial.norm(), g.max_gain, 1e-10 * g.max_gain);
}
