#pragma once
// The linearised Navier-Stokes hydrodynamics of the uniform shear state (SPEC.md section 5) for
// perturbations of (n, T, u_x, u_y, u_z) proportional to exp(i k z + lambda t), k along the
// vorticity direction z. With d/dt x = M(k) x:
//
//   lambda dn  = -i k n du_z
//   lambda dT  = A_n(k) dn + A_T(k) dT - i k B du_z
//   lambda dux = -nu k^2 dux - a duy
//   lambda duy = -nu k^2 duy
//   lambda duz = -(i k / n)(p_n dn + p_T dT) - D k^2 duz
//
//   A_n(k) = (2 a^2 / (3 n)) eta_n - 2 eta a^2 / (3 n^2) - (zeta0 T)_n - 2 mu k^2 / (3 n)
//   A_T(k) = (2 a^2 / (3 n)) eta_T - (zeta0 T)_T - 2 kappa k^2 / (3 n)
//   B = 2 p / (3 n) + zeta_U T,  nu = eta / n,  D = (4 eta / 3 + gamma) / n
//
// (subscripts n, T: partial derivatives at fixed T, fixed n). docs/theory.md derives it. M is
// block diagonal: a 2x2 shear block (u_x, u_y), non-normal and, for a != 0, a Jordan block; and a
// 3x3 longitudinal block (n, T, u_z), which is real in the variables (dn, dT, v = i du_z).
#include <Eigen/Core>
#include <complex>

#include "theory/enskog.hpp"

namespace granshear::theory {

enum class Field : int { density = 0, temperature = 1, ux = 2, uy = 3, uz = 4 };
inline constexpr int kNumFields = 5;
constexpr int index(Field f) {
  return static_cast<int>(f);
}

using Complex = std::complex<double>;
using Matrix5c = Eigen::Matrix<Complex, 5, 5>;
using Vector5c = Eigen::Matrix<Complex, 5, 1>;

class LinearizedHydrodynamics {
 public:
  // About the uniform shear state at the energy-balance shear rate (the steady state).
  LinearizedHydrodynamics(double density, double temperature, double alpha);
  // About uniform shear at a given rate. Unless the rate satisfies the energy balance the base
  // state is not steady (heating_imbalance() != 0) and M is the Jacobian of the right-hand side
  // there.
  LinearizedHydrodynamics(double density, double temperature, double alpha, double shear_rate);

  double density() const { return n_; }
  double temperature() const { return T_; }
  double alpha() const { return alpha_; }
  double shear_rate() const { return a_; }
  const CoefficientsWithDerivatives& coefficients() const { return c_; }

  double kinematic_viscosity() const { return nu_; }    // nu = eta / n
  double longitudinal_viscosity() const { return D_; }  // D = (4 eta / 3 + gamma) / n
  double pressure_n() const { return p_n_; }            // (dp/dn)_T
  double pressure_T() const { return p_T_; }            // (dp/dT)_n
  double A_n(double k) const { return A_n0_ - 2.0 * c_.value.mu * k * k / (3.0 * n_); }
  double A_T(double k) const { return A_T0_ - 2.0 * c_.value.kappa * k * k / (3.0 * n_); }
  double heat_coupling() const { return B_; }  // B = 2 p / (3 n) + zeta_U T
  // 2 eta a^2 / (3 n) - zeta0 T: zero in the steady (energy-balance) state.
  double heating_imbalance() const;

  // The full operator M(k), acting on (dn, dT, du_x, du_y, du_z).
  Matrix5c matrix(double k) const;
  // The shear block on (du_x, du_y).
  Eigen::Matrix2d shear_block(double k) const;
  // The longitudinal block in the real variables (dn, dT, v = i du_z).
  Eigen::Matrix3d longitudinal_block(double k) const;

 private:
  void init();
  double n_, T_, alpha_, a_;
  CoefficientsWithDerivatives c_;
  double nu_ = 0, D_ = 0, p_n_ = 0, p_T_ = 0, A_n0_ = 0, A_T0_ = 0, B_ = 0;
};

}  // namespace granshear::theory
