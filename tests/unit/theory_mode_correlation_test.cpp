// The linear theory in the simulation's mode normalisation (theory/mode_correlation.hpp):
// propagator of the simulation's amplitudes, predicted correlations, branch projectors and the
// long-wave sound speed.
#include <gtest/gtest.h>

#include <cmath>

#include "support/rk4.hpp"
#include "theory/enskog.hpp"
#include "theory/mode_correlation.hpp"

namespace th = granshear::theory;
using th::Field;

namespace {

using granshear::testing::rk4;

th::Vector5c some_perturbation() {
  th::Vector5c x0;
  x0 << th::Complex(0.01, 0.002), th::Complex(-0.02, 0.01), th::Complex(0.3, -0.1),
      th::Complex(0.5, 0.2), th::Complex(-0.1, 0.4);
  return x0;
}

}  // namespace

// A theory perturbation x(t) exp(+ikz), integrated by RK4 (h = 2e-3, as in
// theory_propagator_test: global error < 1e-9 of the solution's scale), seen as the simulation
// sees it, conj(S x(t)) with S = diag(1/n, 1, 1, 1, 1), must equal G(t) conj(S x(0)). This checks
// the conjugation and the relative-density / absolute-temperature conversion together. Also
// G(t) = exp(M_sim t) (RK4 of dA/dt = M_sim A). Tolerance 1e-8 relative.
TEST(TheoryModeCorrelation, SimulationPropagatorEvolvesSimulationAmplitudes) {
  const th::Vector5c x0 = some_perturbation();
  for (double alpha : {1.0, 0.7}) {
    for (double a : {0.0, 0.8}) {
      if (alpha == 1.0 && a != 0.0) continue;
      const th::LinearizedHydrodynamics op = alpha == 1.0
                                                 ? th::LinearizedHydrodynamics(0.25, 0.8, 1.0, 0.0)
                                                 : th::LinearizedHydrodynamics(0.25, 0.8, alpha, a);
      for (double k : {0.1662, 0.3117}) {
        for (double t : {0.7, 9.0}) {
          const int steps = static_cast<int>(std::ceil(t / 2e-3));
          const th::Vector5c xt = rk4(op.matrix(k), x0, t, steps);
          const th::Vector5c A0 = th::to_simulation_amplitude(op, x0);
          const th::Vector5c At = th::simulation_propagator(op, k, t) * A0;
          const th::Vector5c expected = th::to_simulation_amplitude(op, xt);
          const double scale = std::max(A0.norm(), expected.norm());
          EXPECT_LT((At - expected).norm(), 1e-8 * scale)
              << "alpha " << alpha << " a " << a << " k " << k << " t " << t;
          const th::Vector5c num = rk4(th::simulation_operator(op, k), A0, t, steps);
          EXPECT_LT((At - num).norm(), 1e-8 * scale);
        }
      }
    }
  }
}

// Units: a density wave dn = 0.01 n (absolute) is a relative amplitude 0.01 in the simulation; a
// temperature wave stays absolute; the phase is conjugated.
TEST(TheoryModeCorrelation, SimulationNormalisation) {
  const th::LinearizedHydrodynamics op(0.25, 0.8, 0.7, 0.8);
  th::Vector5c x = th::Vector5c::Zero();
  x(th::index(Field::density)) = th::Complex(0.01 * 0.25, 0.005 * 0.25);
  x(th::index(Field::temperature)) = th::Complex(0.02, -0.01);
  const th::Vector5c A = th::to_simulation_amplitude(op, x);
  EXPECT_NEAR(A(0).real(), 0.01, 1e-15);
  EXPECT_NEAR(A(0).imag(), -0.005, 1e-15);
  EXPECT_NEAR(A(1).real(), 0.02, 1e-15);
  EXPECT_NEAR(A(1).imag(), 0.01, 1e-15);
}

// The lift-up in the simulation's correlations: for any C(0), the theory's
//   C_{ux,uy}(t) = e^{-nu k^2 t} (C_{ux,uy}(0) - a t C_{uy,uy}(0)),
//   C_{uy,uy}(t) = e^{-nu k^2 t} C_{uy,uy}(0),
// so a positive shear rate makes <u_x(t) u_y(0)^*> negative and growing linearly at first. This
// is the sign the sheared physics test (modes_sheared_test) checks in the simulation. Rounding:
// 1e-13.
TEST(TheoryModeCorrelation, LiftUpCrossCorrelation) {
  const double a = 0.82;
  const th::LinearizedHydrodynamics op(0.25, 0.8, 0.7, a);
  const double k = 0.3117;
  const double g = op.kinematic_viscosity() * k * k;
  th::Matrix5c C0 = th::Matrix5c::Zero();
  for (int i = 0; i < 5; ++i) C0(i, i) = 1e-3 * (i + 1);
  C0(2, 3) = -2e-4;
  C0(3, 2) = -2e-4;
  for (double t : {0.0, 1.0, 5.0, 20.0}) {
    const th::Matrix5c C = th::predicted_correlation(op, k, t, C0);
    const double e = std::exp(-g * t);
    EXPECT_NEAR(C(2, 3).real(), e * (C0(2, 3).real() - a * t * C0(3, 3).real()), 1e-13);
    EXPECT_NEAR(C(3, 3).real(), e * C0(3, 3).real(), 1e-13);
    EXPECT_NEAR(C(2, 3).imag(), 0.0, 1e-13);
  }
}

// Branch projectors: left_j . right_i = delta_ij (plain product, no conjugation), and left_j G(t) =
// exp(rate_j t) left_j on the (n, T, u_z) block, i.e. the projection of the amplitudes on a branch
// evolves with that branch's (conjugated) eigenvalue alone. Tolerance 1e-10 relative (eigenvector
// accuracy, docs/theory.md).
TEST(TheoryModeCorrelation, ProjectorsIsolateBranches) {
  for (double alpha : {1.0, 0.7}) {
    const th::LinearizedHydrodynamics op(0.25, 1.0, alpha, alpha == 1.0 ? 0.0 : 0.82);
    for (double k : {0.1662, 0.3117, 0.5}) {
      const auto P = th::longitudinal_projectors(op, k);
      const th::Spectrum sp = th::spectrum(op, k);
      for (int j = 0; j < 3; ++j) {
        ASSERT_TRUE(P[j].valid) << "k " << k << " cond " << P[j].condition;
        EXPECT_EQ(P[j].rate, std::conj(sp[P[j].branch].eigenvalue));
        for (int i = 0; i < 3; ++i) {
          EXPECT_NEAR(std::abs(P[j].left.cwiseProduct(P[i].right).sum() - (i == j ? 1.0 : 0.0)),
                      0.0, 1e-10);
        }
      }
      const double t = 3.0;
      const th::Matrix5c G = th::simulation_propagator(op, k, t);
      Eigen::Matrix3cd g;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          g(r, c) = G(th::kLongitudinalFields[r], th::kLongitudinalFields[c]);
        }
      }
      for (int j = 0; j < 3; ++j) {
        const Eigen::RowVector3cd lhs = P[j].left.transpose() * g;
        const Eigen::RowVector3cd rhs = std::exp(P[j].rate * t) * P[j].left.transpose();
        EXPECT_LT((lhs - rhs).norm(), 1e-10 * std::max(1.0, rhs.norm())) << "k " << k;
      }
    }
  }
}

// Elastic fluid: the long-wave sound speed of the operator is the adiabatic Enskog (Carnahan-
// Starling) sound speed c^2 = p_n + (2 p / (3 n^2)) p_T, with p = n T (1 + 4 phi chi); it scales as
// sqrt(T). Tolerance 1e-8 (the k = 1e-5 evaluation is accurate to ~1e-10). For alpha < 1 the
// long-wave roots are real: 0.
TEST(TheoryModeCorrelation, LongWaveSoundSpeed) {
  for (double n : {0.1, 0.25, 0.5}) {
    const double T = 1.3;
    const th::LinearizedHydrodynamics op(n, T, 1.0, 0.0);
    const double phi = M_PI * n / 6.0;
    const double chi = (1 - phi / 2) / std::pow(1 - phi, 3);
    const double dchi = (2.5 - phi) / std::pow(1 - phi, 4);
    const double pstar = 1 + 4 * phi * chi;
    const double p = n * T * pstar;
    const double p_T = n * pstar;
    const double p_n = T * (pstar + n * 4 * (M_PI / 6.0) * (chi + phi * dchi));
    const double c = std::sqrt(p_n + 2 * p * p_T / (3 * n * n));
    EXPECT_NEAR(th::long_wave_sound_speed(op) / c, 1.0, 1e-8) << "n = " << n;
    const th::LinearizedHydrodynamics op1(n, 1.0, 1.0, 0.0);
    EXPECT_NEAR(th::long_wave_sound_speed(op) / th::long_wave_sound_speed(op1), std::sqrt(T), 1e-8);
  }
  EXPECT_EQ(th::long_wave_sound_speed(th::LinearizedHydrodynamics(0.25, 1.0, 0.7)), 0.0);
}
