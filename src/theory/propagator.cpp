#include "theory/propagator.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "theory/spectrum.hpp"

namespace granshear::theory {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

Matrix5c propagator(const LinearizedHydrodynamics& op, double k, double t) {
  constexpr int N = index(Field::density), T = index(Field::temperature), X = index(Field::ux),
                Y = index(Field::uy), Z = index(Field::uz);
  Matrix5c p = Matrix5c::Zero();
  const double decay = std::exp(-op.kinematic_viscosity() * k * k * t);
  p(X, X) = decay;
  p(Y, Y) = decay;
  p(X, Y) = -op.shear_rate() * t * decay;

  const Eigen::Matrix3d r = (op.longitudinal_block(k) * t).exp();
  // Back from (dn, dT, v = i du_z): x = C y with C = diag(1, 1, -i), so P = C exp(R t) C^{-1}.
  const std::array<int, 3> idx = {N, T, Z};
  const std::array<Complex, 3> c = {Complex(1.0), Complex(1.0), Complex(0.0, -1.0)};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p(idx[i], idx[j]) = c[i] * r(i, j) / c[j];
  }
  return p;
}

Matrix5c scaled_propagator(const LinearizedHydrodynamics& op, double k, double t) {
  const Eigen::Matrix<double, 5, 1> s = thermal_scales(op);
  Matrix5c p = propagator(op, k, t);
  for (int i = 0; i < kNumFields; ++i) {
    for (int j = 0; j < kNumFields; ++j) p(i, j) *= s(j) / s(i);
  }
  return p;
}

double gain(const LinearizedHydrodynamics& op, double k, double t) {
  Eigen::JacobiSVD<Matrix5c> svd(scaled_propagator(op, k, t));
  return svd.singularValues()(0);
}

double lift_up_response(const LinearizedHydrodynamics& op, double k, double t) {
  return -op.shear_rate() * t * std::exp(-op.kinematic_viscosity() * k * k * t);
}

TransientGain transient_gain(const LinearizedHydrodynamics& op, double k) {
  TransientGain g;
  g.k = k;
  const double nuk2 = op.kinematic_viscosity() * k * k;
  if (nuk2 > 0.0) {
    g.lift_up_time = 1.0 / nuk2;
    g.lift_up_gain = std::abs(op.shear_rate()) / (std::numbers::e * nuk2);
  } else {
    g.lift_up_time = kInf;
    g.lift_up_gain = op.shear_rate() != 0.0 ? kInf : 0.0;
  }

  const Spectrum s = spectrum(op, k);
  const double growth = s.growth_rate();
  if (!(growth < 0.0)) {
    g.bounded = false;
    g.max_gain = kInf;
    g.time_of_max = kInf;
    g.optimal_initial = Vector5c::Zero();
    return g;
  }
  // The slowest decay sets the horizon; the fastest rate sets the first time to look at.
  double fastest = 0.0;
  for (const Mode& m : s.modes) fastest = std::max(fastest, std::abs(m.eigenvalue));
  fastest = std::max({fastest, std::abs(op.shear_rate()), -growth});
  const double t0 = 1e-3 / fastest;
  const double t1 = 40.0 / (-growth);
  const int points = 400;
  const double ratio = std::pow(t1 / t0, 1.0 / (points - 1));
  double best_t = 0.0, best = 1.0;  // gain(0) = 1
  double prev_t = 0.0, next_t = t0;
  double t = t0;
  for (int i = 0; i < points; ++i, t *= ratio) {
    const double gt = gain(op, k, t);
    if (gt > best) {
      best = gt;
      best_t = t;
      prev_t = t / ratio;
      next_t = t * ratio;
    }
  }
  if (best_t > 0.0) {
    const auto r = boost::math::tools::brent_find_minima(
        [&](double tt) { return -gain(op, k, tt); }, prev_t, next_t, 40);
    if (-r.second > best) {
      best = -r.second;
      best_t = r.first;
    }
  }
  g.max_gain = best;
  g.time_of_max = best_t;
  if (best_t > 0.0) {
    Eigen::JacobiSVD<Matrix5c> svd(scaled_propagator(op, k, best_t), Eigen::ComputeFullV);
    g.optimal_initial = svd.matrixV().col(0);
  } else {
    g.optimal_initial = Vector5c::Zero();
  }
  return g;
}

}  // namespace granshear::theory
