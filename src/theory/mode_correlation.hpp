#pragma once
// The linear theory in the normalisation of the simulation's Fourier modes, for comparing
// measured mode time series and time-correlation matrices with exp(M t) (issue 9).
//
// The simulation stores, at k = 2 pi m / L along z (observables/fourier_modes.hpp),
//   A_f = (2 / N) sum_j f_j exp(+i k z_j),   f = 1 (density), V^2/3 - Tbar, V_x, V_y, V_z,
// i.e. the coefficient of exp(-i k z) of the fields n(z) / n (RELATIVE density), T(z) - T
// (ABSOLUTE temperature) and u(z) (absolute velocity). The theory's M(k) (linear_operator.hpp)
// acts on x = (dn, dT, du_x, du_y, du_z) in absolute units for perturbations x exp(+i k z). Hence
//   A = conj(S x),   S = diag(1/n, 1, 1, 1, 1),
// and the simulation's amplitudes obey
//   dA/dt = M_sim A,   M_sim = S conj(M(k)) S^-1,   A(t) = G(t) A(0),   G(t) = S conj(exp(M t))
//   S^-1.
// An eigenvalue lambda of M appears in the simulation as conj(lambda): decay rate -Re lambda,
// frequency -Im lambda (the amplitude turns as exp(-i Im(lambda) t)).
//
// Correlations. For the stationary fluctuations of a linear(ised) system the regression of the
// fluctuations (Onsager; it holds in a non-equilibrium steady state as long as the hydrodynamic
// modes obey the linear equations) gives, for t >= 0,
//   C(t) = < A(t) A(0)^dagger > = G(t) C(0).
// predicted_correlation() evaluates it with a measured C(0).
//
// Header-only (inline): nothing here needs its own translation unit.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>

#include "theory/linear_operator.hpp"
#include "theory/propagator.hpp"
#include "theory/spectrum.hpp"

namespace granshear::theory {

// diag(S) = (1/n, 1, 1, 1, 1): simulation amplitude = conj(S x).
inline Eigen::Matrix<double, 5, 1> simulation_scales(const LinearizedHydrodynamics& op) {
  Eigen::Matrix<double, 5, 1> s;
  s << 1.0 / op.density(), 1.0, 1.0, 1.0, 1.0;
  return s;
}

// A theory perturbation (absolute units, exp(+i k z)) as the simulation would store it.
inline Vector5c to_simulation_amplitude(const LinearizedHydrodynamics& op, const Vector5c& x) {
  return (simulation_scales(op).cast<Complex>().asDiagonal() * x).conjugate();
}

// M_sim = S conj(M(k)) S^-1.
inline Matrix5c simulation_operator(const LinearizedHydrodynamics& op, double k) {
  const Eigen::Matrix<double, 5, 1> s = simulation_scales(op);
  Matrix5c m = op.matrix(k).conjugate();
  for (int i = 0; i < kNumFields; ++i) {
    for (int j = 0; j < kNumFields; ++j) m(i, j) *= s(i) / s(j);
  }
  return m;
}

// G(t) = S conj(exp(M(k) t)) S^-1: A(t) = G(t) A(0) for the simulation's amplitudes.
inline Matrix5c simulation_propagator(const LinearizedHydrodynamics& op, double k, double t) {
  const Eigen::Matrix<double, 5, 1> s = simulation_scales(op);
  Matrix5c g = propagator(op, k, t).conjugate();
  for (int i = 0; i < kNumFields; ++i) {
    for (int j = 0; j < kNumFields; ++j) g(i, j) *= s(i) / s(j);
  }
  return g;
}

// C(t) = G(t) C(0) for t >= 0 (C(0) measured, in the simulation's normalisation).
inline Matrix5c predicted_correlation(const LinearizedHydrodynamics& op, double k, double t,
                                      const Matrix5c& C0) {
  return simulation_propagator(op, k, t) * C0;
}

// Projection of the simulation's (n, T, u_z) amplitudes on one longitudinal branch:
// p(t) = left . (A_n, A_T, A_uz) (no conjugation) evolves as exp(rate t) p(0) under the linear
// theory, rate = conj(lambda) of the branch. `right` is the branch's eigenvector in the same
// variables, normalised so that left . right = 1 (thermal-unit length one before that). The
// three projections are the rows of R^-1 with R = [right_heat, right_sound+, right_sound-]; near
// an exceptional point R is nearly singular: `condition` = ||R||_F ||R^-1||_F, and
// valid = condition < 1e8.
struct LongitudinalProjector {
  Branch branch = Branch::heat;
  Complex rate;  // conj(lambda): the simulation's exponent
  Eigen::Vector3cd left, right;
  double condition = 0;
  bool valid = false;
};

// Indices of (n, T, u_z) in the 5-vector.
inline constexpr std::array<int, 3> kLongitudinalFields = {
    index(Field::density), index(Field::temperature), index(Field::uz)};

inline std::array<LongitudinalProjector, 3> longitudinal_projectors(
    const LinearizedHydrodynamics& op, double k) {
  const Spectrum sp = spectrum(op, k);
  const std::array<Branch, 3> br = {Branch::heat, Branch::sound_plus, Branch::sound_minus};
  const Eigen::Matrix<double, 5, 1> s = simulation_scales(op);
  const double thermal[3] = {1.0, op.temperature(), std::sqrt(op.temperature())};
  Eigen::Matrix3cd R;
  for (int j = 0; j < 3; ++j) {
    const Vector5c& v = sp[br[j]].vector;
    Eigen::Vector3cd r;
    for (int i = 0; i < 3; ++i) {
      const int f = kLongitudinalFields[i];
      r(i) = std::conj(s(f) * v(f));
    }
    // Unit length in thermal units (dn/n, dT/T, du_z/sqrt T) of the simulation's variables.
    double norm = 0;
    for (int i = 0; i < 3; ++i) norm += std::norm(r(i) / thermal[i]);
    R.col(j) = r / std::sqrt(norm);
  }
  const Eigen::FullPivLU<Eigen::Matrix3cd> lu(R);
  const Eigen::Matrix3cd W =
      lu.isInvertible() ? Eigen::Matrix3cd(lu.inverse()) : Eigen::Matrix3cd::Zero();
  // Frobenius condition number ||R|| ||R^-1|| (within a factor 3 of the 2-norm one).
  const double cond =
      lu.isInvertible() ? R.norm() * W.norm() : std::numeric_limits<double>::infinity();
  std::array<LongitudinalProjector, 3> out;
  for (int j = 0; j < 3; ++j) {
    out[j].branch = br[j];
    out[j].rate = std::conj(sp[br[j]].eigenvalue);
    out[j].right = R.col(j);
    out[j].left = W.row(j).transpose();
    out[j].condition = cond;
    out[j].valid = cond < 1e8;
  }
  return out;
}

// Long-wave sound speed of the operator: lim_{k -> 0} max |Im lambda(k)| / k over the
// longitudinal roots, evaluated at k = 1e-5 (the O(k^2) damping correction to the frequency is
// then ~1e-10 relative). At alpha = 1 this is the ADIABATIC Enskog sound speed,
// c^2 = p_n + (2 p / (3 n^2)) p_T (Carnahan-Starling pressure). For alpha < 1 the long-wave roots
// are real (temperature relaxes at zeta0 and is slaved to the density) and the result is 0.
inline double long_wave_sound_speed(const LinearizedHydrodynamics& op) {
  const double k = 1e-5;
  Eigen::EigenSolver<Eigen::Matrix3d> es(op.longitudinal_block(k), false);
  double w = 0;
  for (int j = 0; j < 3; ++j) w = std::max(w, std::abs(es.eigenvalues()(j).imag()));
  return w / k;
}

}  // namespace granshear::theory
