#include "theory/linear_operator.hpp"

#include <cmath>
#include <stdexcept>

#include "theory/uniform_shear.hpp"

namespace granshear::theory {

LinearizedHydrodynamics::LinearizedHydrodynamics(double density, double temperature, double alpha)
    : n_(density),
      T_(temperature),
      alpha_(alpha),
      a_(energy_balance_shear_rate(density, temperature, alpha)),
      c_(enskog_coefficients_with_derivatives(density, temperature, alpha)) {
  init();
}

LinearizedHydrodynamics::LinearizedHydrodynamics(double density, double temperature, double alpha,
                                                 double shear_rate)
    : n_(density),
      T_(temperature),
      alpha_(alpha),
      a_(shear_rate),
      c_(enskog_coefficients_with_derivatives(density, temperature, alpha)) {
  if (!std::isfinite(shear_rate)) throw std::invalid_argument("shear rate must be finite");
  init();
}

void LinearizedHydrodynamics::init() {
  const Coefficients& v = c_.value;
  const Coefficients& dn = c_.d_density;
  const Coefficients& dT = c_.d_temperature;
  const double a2 = a_ * a_;
  nu_ = v.eta / n_;
  D_ = (4.0 / 3.0 * v.eta + v.gamma) / n_;
  p_n_ = dn.p;
  p_T_ = dT.p;
  // Perturbed heating (2/(3n)) eta a^2 and cooling zeta0 T, at k = 0.
  A_n0_ = 2.0 * a2 / (3.0 * n_) * dn.eta - 2.0 * v.eta * a2 / (3.0 * n_ * n_) - dn.zeta0 * T_;
  A_T0_ = 2.0 * a2 / (3.0 * n_) * dT.eta - (dT.zeta0 * T_ + v.zeta0);
  B_ = 2.0 * v.p / (3.0 * n_) + v.zeta_U * T_;
}

double LinearizedHydrodynamics::heating_imbalance() const {
  return 2.0 * c_.value.eta * a_ * a_ / (3.0 * n_) - c_.value.zeta0 * T_;
}

Matrix5c LinearizedHydrodynamics::matrix(double k) const {
  const Complex ik(0.0, k);
  const double k2 = k * k;
  constexpr int N = index(Field::density), T = index(Field::temperature), X = index(Field::ux),
                Y = index(Field::uy), Z = index(Field::uz);
  Matrix5c m = Matrix5c::Zero();
  m(N, Z) = -ik * n_;
  m(T, N) = A_n(k);
  m(T, T) = A_T(k);
  m(T, Z) = -ik * B_;
  m(X, X) = -nu_ * k2;
  m(X, Y) = -a_;
  m(Y, Y) = -nu_ * k2;
  m(Z, N) = -ik * p_n_ / n_;
  m(Z, T) = -ik * p_T_ / n_;
  m(Z, Z) = -D_ * k2;
  return m;
}

Eigen::Matrix2d LinearizedHydrodynamics::shear_block(double k) const {
  Eigen::Matrix2d m;
  m << -nu_ * k * k, -a_, 0.0, -nu_ * k * k;
  return m;
}

Eigen::Matrix3d LinearizedHydrodynamics::longitudinal_block(double k) const {
  // v = i du_z: lambda dn = -k n v, lambda dT = A_n dn + A_T dT - k B v,
  // lambda v = (k / n)(p_n dn + p_T dT) - D k^2 v.
  Eigen::Matrix3d m;
  m << 0.0, 0.0, -k * n_,       //
      A_n(k), A_T(k), -k * B_,  //
      k * p_n_ / n_, k * p_T_ / n_, -D_ * k * k;
  return m;
}

}  // namespace granshear::theory
