#include "theory/linear_operator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "theory/uniform_shear.hpp"

namespace granshear::theory {

LinearizedHydrodynamics::LinearizedHydrodynamics(double density, double temperature, double alpha)
    : n_(density),
      T_(temperature),
      alpha_(alpha),
      a_(energy_balance_shear_rate(density, temperature, alpha)),
      dim_(kDimension),
      c_(enskog_coefficients_with_derivatives(density, temperature, alpha)) {
  init();
}

LinearizedHydrodynamics::LinearizedHydrodynamics(double density, double temperature, double alpha,
                                                 double shear_rate, int dimension)
    : n_(density),
      T_(temperature),
      alpha_(alpha),
      a_(shear_rate),
      dim_(dimension),
      c_(enskog_coefficients_with_derivatives(density, temperature, alpha, dimension)) {
  if (!std::isfinite(shear_rate)) throw std::invalid_argument("shear rate must be finite");
  init();
}

LinearizedHydrodynamics LinearizedHydrodynamics::steady(double density, double temperature,
                                                        double alpha, int dimension) {
  return LinearizedHydrodynamics(density, temperature, alpha,
                                 energy_balance_shear_rate(density, temperature, alpha, dimension),
                                 dimension);
}

void LinearizedHydrodynamics::init() {
  const Coefficients& v = c_.value;
  const Coefficients& dn = c_.d_density;
  const Coefficients& dT = c_.d_temperature;
  const double a2 = a_ * a_;
  const double d = dim_;
  nu_ = v.eta / n_;
  // (2 (d - 1)/d) eta + gamma: 4 eta / 3 + gamma in d = 3.
  D_ = (dim_ == 3 ? 4.0 / 3.0 * v.eta + v.gamma : 2.0 * (d - 1.0) / d * v.eta + v.gamma) / n_;
  p_n_ = dn.p;
  p_T_ = dT.p;
  // Perturbed heating (2/(d n)) eta a^2 and cooling zeta0 T, at k = 0.
  A_n0_ = 2.0 * a2 / (d * n_) * dn.eta - 2.0 * v.eta * a2 / (d * n_ * n_) - dn.zeta0 * T_;
  A_T0_ = 2.0 * a2 / (d * n_) * dT.eta - (dT.zeta0 * T_ + v.zeta0);
  B_ = 2.0 * v.p / (d * n_) + v.zeta_U * T_;
}

double LinearizedHydrodynamics::heating_imbalance() const {
  return 2.0 * c_.value.eta * a_ * a_ / (dim_ * n_) - c_.value.zeta0 * T_;
}

void LinearizedHydrodynamics::require_three_dimensions(const char* what) const {
  if (dim_ != 3) {
    throw std::invalid_argument(std::string(what) +
                                ": defined for k along z in d = 3 only (d = 2: use "
                                "real_operator / directional_eigenvalues, k along y)");
  }
}

std::pair<double, double> LinearizedHydrodynamics::components(double k, double theta) const {
  if (dim_ == 2) return {k, 0.0};  // d = 2: the only stationary direction is y
  if (theta == 0.0) return {0.0, k};
  return {k * std::sin(theta), k * std::cos(theta)};
}

Matrix5c LinearizedHydrodynamics::matrix(double k_y, double k_z) const {
  if (dim_ == 2) k_z = 0.0;
  const double k2 = k_y * k_y + k_z * k_z;
  const double k = std::sqrt(k2);
  constexpr int N = index(Field::density), T = index(Field::temperature), X = index(Field::ux),
                Y = index(Field::uy), Z = index(Field::uz);
  const Complex iky(0.0, k_y), ikz(0.0, k_z);
  const Coefficients& dn = c_.d_density;
  const Coefficients& dT = c_.d_temperature;
  const double dv = D_ - nu_;  // the extra longitudinal damping
  Matrix5c m = Matrix5c::Zero();
  m(N, Y) = -iky * n_;
  m(N, Z) = -ikz * n_;
  m(T, N) = A_n(k);
  m(T, T) = A_T(k);
  m(T, X) = iky * viscous_heating_coupling();
  m(T, Y) = -iky * B_;
  m(T, Z) = -ikz * B_;
  m(X, N) = iky * (a_ * dn.eta / n_);
  m(X, T) = iky * (a_ * dT.eta / n_);
  m(X, X) = -nu_ * k2;
  m(X, Y) = -a_;
  m(Y, N) = -iky * p_n_ / n_;
  m(Y, T) = -iky * p_T_ / n_;
  m(Y, Y) = -(nu_ * (k_z * k_z) + D_ * (k_y * k_y));
  m(Y, Z) = -dv * k_y * k_z;
  if (dim_ == 3) {
    m(Z, N) = -ikz * p_n_ / n_;
    m(Z, T) = -ikz * p_T_ / n_;
    m(Z, Y) = -dv * k_z * k_y;
    m(Z, Z) = -(nu_ * (k_y * k_y) + D_ * (k_z * k_z));
  }
  return m;
}

Eigen::MatrixXd LinearizedHydrodynamics::real_operator(double k_y, double k_z) const {
  if (dim_ == 2) k_z = 0.0;
  const int size = dim_ + 2;
  const double k2 = k_y * k_y + k_z * k_z;
  const double k = std::sqrt(k2);
  constexpr int N = 0, T = 1, X = 2, Y = 3, Z = 4;
  const Coefficients& dn = c_.d_density;
  const Coefficients& dT = c_.d_temperature;
  const double dv = D_ - nu_;
  // Variables (dn, dT, w = i du): every entry of M becomes real.
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size, size);
  m(N, Y) = -k_y * n_;
  m(T, N) = A_n(k);
  m(T, T) = A_T(k);
  m(T, X) = k_y * viscous_heating_coupling();
  m(T, Y) = -k_y * B_;
  m(X, N) = -k_y * a_ * dn.eta / n_;
  m(X, T) = -k_y * a_ * dT.eta / n_;
  m(X, X) = -nu_ * k2;
  m(X, Y) = -a_;
  m(Y, N) = k_y * p_n_ / n_;
  m(Y, T) = k_y * p_T_ / n_;
  m(Y, Y) = -(nu_ * (k_z * k_z) + D_ * (k_y * k_y));
  if (dim_ == 3) {
    m(N, Z) = -k_z * n_;
    m(T, Z) = -k_z * B_;
    m(Y, Z) = -dv * k_y * k_z;
    m(Z, N) = k_z * p_n_ / n_;
    m(Z, T) = k_z * p_T_ / n_;
    m(Z, Y) = -dv * k_z * k_y;
    m(Z, Z) = -(nu_ * (k_y * k_y) + D_ * (k_z * k_z));
  }
  return m;
}

Matrix5c LinearizedHydrodynamics::matrix(double k) const {
  if (dim_ == 2) return matrix(k, 0.0);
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
  require_three_dimensions("shear_block");
  Eigen::Matrix2d m;
  m << -nu_ * k * k, -a_, 0.0, -nu_ * k * k;
  return m;
}

Eigen::Matrix3d LinearizedHydrodynamics::longitudinal_block(double k) const {
  // v = i du_z: lambda dn = -k n v, lambda dT = A_n dn + A_T dT - k B v,
  // lambda v = (k / n)(p_n dn + p_T dT) - D k^2 v.
  require_three_dimensions("longitudinal_block");
  Eigen::Matrix3d m;
  m << 0.0, 0.0, -k * n_,       //
      A_n(k), A_T(k), -k * B_,  //
      k * p_n_ / n_, k * p_T_ / n_, -D_ * k * k;
  return m;
}

}  // namespace granshear::theory
