#pragma once
// The linearised Navier-Stokes hydrodynamics of the uniform shear state (docs/theory.md section 3)
// for perturbations of (n, T, u_x, u_y, u_z) proportional to exp(i k z + lambda t), k along the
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
// (subscripts n, T: partial derivatives at fixed T, fixed n; written for d = 3: 2/(3n) is 2/(d n)
// and 4/3 is 2 (d - 1)/d in d dimensions). docs/theory.md derives it. M is
// block diagonal: a 2x2 shear block (u_x, u_y), non-normal and, for a != 0, a Jordan block; and a
// 3x3 longitudinal block (n, T, u_z), which is real in the variables (dn, dT, v = i du_z).
//
// Every wavevector without an x component, k = (0, k_y, k_z) = k (0, sin theta, cos theta), is left
// unchanged by the shear, so M(k_y, k_z) is time independent (docs/theory.md section 3b). For
// k_y != 0 three more couplings appear: the perturbed shear stress -a (eta_n dn + eta_T dT) in the
// u_x balance, i k_y a (eta_n dn + eta_T dT) / n; the perturbed viscous heating
// (4 eta a / (d n)) i k_y du_x; and the shear term -a du_y, where u_y now has a longitudinal part.
// In d = 2 (hard disks; no z) the only stationary direction is y.
#include <Eigen/Core>
#include <complex>
#include <utility>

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
  // In d = 2 (disks) or d = 3 (spheres).
  LinearizedHydrodynamics(double density, double temperature, double alpha, double shear_rate,
                          int dimension = kDimension);
  // About the steady state (energy-balance shear rate) in d dimensions.
  static LinearizedHydrodynamics steady(double density, double temperature, double alpha,
                                        int dimension = kDimension);

  double density() const { return n_; }
  double temperature() const { return T_; }
  double alpha() const { return alpha_; }
  double shear_rate() const { return a_; }
  int dimension() const { return dim_; }
  const CoefficientsWithDerivatives& coefficients() const { return c_; }

  double kinematic_viscosity() const { return nu_; }  // nu = eta / n
  // D = (2 (d - 1) eta / d + gamma) / n: (4 eta / 3 + gamma) / n in d = 3.
  double longitudinal_viscosity() const { return D_; }
  double pressure_n() const { return p_n_; }  // (dp/dn)_T
  double pressure_T() const { return p_T_; }  // (dp/dT)_n
  double A_n(double k) const { return A_n0_ - 2.0 * c_.value.mu * k * k / (dim_ * n_); }
  double A_T(double k) const { return A_T0_ - 2.0 * c_.value.kappa * k * k / (dim_ * n_); }
  double heat_coupling() const { return B_; }  // B = 2 p / (d n) + zeta_U T
  // 4 eta a / (d n): the perturbed viscous heating per unit i k_y du_x.
  double viscous_heating_coupling() const { return 4.0 * c_.value.eta * a_ / (dim_ * n_); }
  // 2 eta a^2 / (d n) - zeta0 T: zero in the steady (energy-balance) state.
  double heating_imbalance() const;

  // The full operator M(k) for k along z (d = 3) or along y (d = 2), acting on
  // (dn, dT, du_x, du_y, du_z).
  Matrix5c matrix(double k) const;
  // M for k = (0, k_y, k_z), on (dn, dT, du_x, du_y, du_z); matrix(0, k) == matrix(k) in d = 3.
  // In d = 2 k_z is ignored and the u_z row and column are zero (there is no u_z).
  Matrix5c matrix(double k_y, double k_z) const;
  // The same operator in the real variables (dn, dT, i du_x, i du_y[, i du_z]): (d + 2) x (d + 2).
  Eigen::MatrixXd real_operator(double k_y, double k_z) const;
  // (k_y, k_z) = k (sin theta, cos theta) in d = 3, (k, 0) in d = 2 (theta ignored).
  std::pair<double, double> components(double k, double theta) const;
  // The shear block on (du_x, du_y) and the longitudinal block in the real variables
  // (dn, dT, v = i du_z), for k along z; d = 3 only (std::invalid_argument otherwise).
  Eigen::Matrix2d shear_block(double k) const;
  Eigen::Matrix3d longitudinal_block(double k) const;

 private:
  void init();
  void require_three_dimensions(const char* what) const;
  double n_, T_, alpha_, a_;
  int dim_ = kDimension;
  CoefficientsWithDerivatives c_;
  double nu_ = 0, D_ = 0, p_n_ = 0, p_T_ = 0, A_n0_ = 0, A_T0_ = 0, B_ = 0;
};

}  // namespace granshear::theory
