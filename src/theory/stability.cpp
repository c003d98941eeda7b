#include "theory/stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshear::theory {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Largest real part of the longitudinal eigenvalues.
double longitudinal_growth(const LinearizedHydrodynamics& op, double k) {
  const Eigen::Vector3cd lam = op.longitudinal_block(k).eigenvalues();
  return std::max({lam(0).real(), lam(1).real(), lam(2).real()});
}

template <class F>
double bracketed_root(F f, double lo, double hi, double f_lo, double f_hi) {
  boost::uintmax_t max_iter = 200;
  const auto r = boost::math::tools::toms748_solve(
      f, lo, hi, f_lo, f_hi, boost::math::tools::eps_tolerance<double>(50), max_iter);
  return 0.5 * (r.first + r.second);
}

}  // namespace

double instability_discriminant(const LinearizedHydrodynamics& op, double k) {
  return op.pressure_n() * op.A_T(k) - op.pressure_T() * op.A_n(k);
}

double critical_wavevector_closed_form(const LinearizedHydrodynamics& op) {
  const double num = instability_discriminant(op, 0.0);
  const Coefficients& c = op.coefficients().value;
  const double den = op.pressure_n() * c.kappa - op.pressure_T() * c.mu;
  if (num <= 0.0) return den >= 0.0 ? 0.0 : kInf;  // (num <= 0, den < 0: unstable at large k)
  if (den <= 0.0) return kInf;
  return std::sqrt(3.0 * op.density() * num / (2.0 * den));
}

double critical_wavevector_crossing(const LinearizedHydrodynamics& op, double k_max) {
  auto f = [&](double k) { return longitudinal_growth(op, k); };
  double k_lo = 1e-4;
  double f_lo = f(k_lo);
  if (f_lo <= 0.0) return 0.0;
  const double ratio = 1.1;
  for (double k = k_lo * ratio; k <= k_max * ratio; k *= ratio) {
    const double fk = f(k);
    if (fk <= 0.0) {
      if (fk == 0.0) return k;
      return bracketed_root(f, k_lo, k, f_lo, fk);
    }
    k_lo = k;
    f_lo = fk;
  }
  return kInf;
}

double box_length(double density, double particles) {
  if (!(density > 0.0) || !(particles > 0.0)) {
    throw std::invalid_argument("box_length: density and particle number must be positive");
  }
  return std::cbrt(particles / density);
}

double box_wavevector(double density, double particles) {
  return kTwoPi / box_length(density, particles);
}

double critical_particle_number(double density, double k_c) {
  if (k_c <= 0.0) return kInf;
  if (std::isinf(k_c)) return 0.0;
  const double l = kTwoPi / k_c;
  return density * l * l * l;
}

double critical_alpha(double density, double particles, double alpha_min) {
  const double k = box_wavevector(density, particles);
  // Unstable at the box wavevector iff the discriminant there is positive (T drops out).
  auto h = [&](double alpha) {
    return instability_discriminant(LinearizedHydrodynamics(density, 1.0, alpha), k);
  };
  const double step = 0.005;
  double a_hi = 1.0;
  double h_hi = h(a_hi);
  if (h_hi > 0.0) return 1.0;
  for (double a = 1.0 - step; a >= alpha_min - 1e-12; a -= step) {
    const double ha = h(a);
    if (ha > 0.0) return bracketed_root(h, a, a_hi, ha, h_hi);
    a_hi = a;
    h_hi = ha;
  }
  return kNaN;
}

StabilitySummary stability_summary(double density, double alpha, double particles,
                                   double temperature) {
  StabilitySummary s;
  s.density = density;
  s.temperature = temperature;
  s.alpha = alpha;
  s.particles = particles;
  s.box_length = box_length(density, particles);
  s.k_box = kTwoPi / s.box_length;
  const LinearizedHydrodynamics op(density, temperature, alpha);
  s.shear_rate = op.shear_rate();
  s.k_c = critical_wavevector_closed_form(op);
  s.k_c_crossing = critical_wavevector_crossing(op);
  s.N_c = critical_particle_number(density, s.k_c);
  s.alpha_c = critical_alpha(density, particles);
  s.growth_rate = spectrum(op, s.k_box).growth_rate();
  s.unstable = s.growth_rate > 0.0;
  return s;
}

std::vector<Spectrum> dispersion(const LinearizedHydrodynamics& op, double k_max, int points) {
  std::vector<Spectrum> out;
  out.reserve(static_cast<std::size_t>(std::max(points, 0)));
  for (int i = 0; i < points; ++i) {
    const double k = points > 1 ? k_max * i / (points - 1) : k_max;
    out.push_back(spectrum(op, k));
  }
  return out;
}

std::vector<AlphaCurvePoint> critical_curve_vs_alpha(double density, int points, double alpha_min) {
  std::vector<AlphaCurvePoint> out;
  for (int i = 0; i < points; ++i) {
    const double alpha = points > 1 ? alpha_min + (1.0 - alpha_min) * i / (points - 1) : alpha_min;
    const LinearizedHydrodynamics op(density, 1.0, alpha);
    const double kc = critical_wavevector_closed_form(op);
    out.push_back({alpha, kc, critical_particle_number(density, kc)});
  }
  return out;
}

std::vector<BoundaryPoint> stability_boundary(double particles, double density_min,
                                              double density_max, int points) {
  std::vector<BoundaryPoint> out;
  for (int i = 0; i < points; ++i) {
    const double n =
        points > 1 ? density_min + (density_max - density_min) * i / (points - 1) : density_min;
    out.push_back({n, critical_alpha(n, particles)});
  }
  return out;
}

}  // namespace granshear::theory
