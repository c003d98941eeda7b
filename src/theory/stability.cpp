#include "theory/stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace granshear::theory {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Largest real part of the longitudinal eigenvalues (k along z, d = 3), or of the whole operator
// in any other direction.
double longitudinal_growth(const LinearizedHydrodynamics& op, double k, double theta = 0.0) {
  if (op.dimension() == 3 && theta == 0.0) {
    const Eigen::Vector3cd lam = op.longitudinal_block(k).eigenvalues();
    return std::max({lam(0).real(), lam(1).real(), lam(2).real()});
  }
  double g = -kInf;
  for (const Complex& l : directional_eigenvalues(op, k, theta)) g = std::max(g, l.real());
  return g;
}

void check_theta(double theta) {
  if (!(theta >= 0.0 && theta <= 0.5 * std::numbers::pi + 1e-12)) {
    throw std::invalid_argument("wavevector angle theta " + std::to_string(theta) +
                                " is outside [0, pi/2]");
  }
}

template <class F>
double bracketed_root(F f, double lo, double hi, double f_lo, double f_hi) {
  boost::uintmax_t max_iter = 200;
  const auto r = boost::math::tools::toms748_solve(
      f, lo, hi, f_lo, f_hi, boost::math::tools::eps_tolerance<double>(50), max_iter);
  return 0.5 * (r.first + r.second);
}

}  // namespace

std::vector<Complex> directional_eigenvalues(const LinearizedHydrodynamics& op, double k,
                                             double theta) {
  const auto [ky, kz] = op.components(k, theta);
  const Eigen::VectorXcd lam = op.real_operator(ky, kz).eigenvalues();
  std::vector<Complex> out(lam.data(), lam.data() + lam.size());
  std::sort(out.begin(), out.end(), [](const Complex& p, const Complex& q) {
    return p.real() != q.real() ? p.real() > q.real() : p.imag() > q.imag();
  });
  return out;
}

double growth_rate(const LinearizedHydrodynamics& op, double k, double theta) {
  if (op.dimension() == 3 && theta == 0.0) return spectrum(op, k).growth_rate();
  return directional_eigenvalues(op, k, theta).front().real();
}

double instability_discriminant(const LinearizedHydrodynamics& op, double k, double theta) {
  const double base = op.pressure_n() * op.A_T(k) - op.pressure_T() * op.A_n(k);
  const double s = op.components(1.0, theta).first;  // sin theta (1 in d = 2)
  if (s == 0.0) return base;
  const Coefficients& dn = op.coefficients().d_density;
  const Coefficients& dT = op.coefficients().d_temperature;
  const double a = op.shear_rate();
  return base + 4.0 * a * a * s * s / (op.dimension() * op.density()) *
                    (op.pressure_T() * dn.eta - op.pressure_n() * dT.eta);
}

double critical_wavevector_closed_form(const LinearizedHydrodynamics& op, double theta) {
  check_theta(theta);
  const double num = instability_discriminant(op, 0.0, theta);
  const Coefficients& c = op.coefficients().value;
  const double den = op.pressure_n() * c.kappa - op.pressure_T() * c.mu;
  if (num <= 0.0) return den >= 0.0 ? 0.0 : kInf;  // (num <= 0, den < 0: unstable at large k)
  if (den <= 0.0) return kInf;
  return std::sqrt(op.dimension() * op.density() * num / (2.0 * den));
}

double critical_wavevector_crossing(const LinearizedHydrodynamics& op, double k_max, double theta) {
  check_theta(theta);
  auto f = [&](double k) { return longitudinal_growth(op, k, theta); };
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

double box_length(double density, double particles, int dimension) {
  check_dimension(dimension);
  if (!(density > 0.0) || !(particles > 0.0)) {
    throw std::invalid_argument("box_length: density and particle number must be positive");
  }
  return dimension == 2 ? std::sqrt(particles / density) : std::cbrt(particles / density);
}

double box_wavevector(double density, double particles, int dimension) {
  return kTwoPi / box_length(density, particles, dimension);
}

double critical_particle_number(double density, double k_c, int dimension) {
  if (k_c <= 0.0) return kInf;
  if (std::isinf(k_c)) return 0.0;
  const double l = kTwoPi / k_c;
  return dimension == 2 ? density * l * l : density * l * l * l;
}

double critical_alpha(double density, double particles, double alpha_min, int dimension,
                      double theta) {
  const double k = box_wavevector(density, particles, dimension);
  // Unstable at the box wavevector iff the discriminant there is positive (T drops out).
  auto h = [&](double alpha) {
    return instability_discriminant(LinearizedHydrodynamics::steady(density, 1.0, alpha, dimension),
                                    k, theta);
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
                                   double temperature, int dimension) {
  StabilitySummary s;
  s.dimension = dimension;
  s.density = density;
  s.temperature = temperature;
  s.alpha = alpha;
  s.particles = particles;
  s.box_length = box_length(density, particles, dimension);
  s.k_box = kTwoPi / s.box_length;
  const LinearizedHydrodynamics op =
      LinearizedHydrodynamics::steady(density, temperature, alpha, dimension);
  s.shear_rate = op.shear_rate();
  s.k_c = critical_wavevector_closed_form(op);
  s.k_c_crossing = critical_wavevector_crossing(op);
  s.N_c = critical_particle_number(density, s.k_c, dimension);
  s.alpha_c = critical_alpha(density, particles, 0.005, dimension);
  s.growth_rate = growth_rate(op, s.k_box);
  s.unstable = s.growth_rate > 0.0;
  return s;
}

std::vector<DirectionPoint> critical_wavevector_vs_direction(const LinearizedHydrodynamics& op,
                                                             int points) {
  std::vector<DirectionPoint> out;
  const int m = op.dimension() == 2 ? 1 : std::max(points, 1);
  for (int i = 0; i < m; ++i) {
    const double theta = op.dimension() == 2   ? 0.5 * std::numbers::pi
                         : m > 1 && i == m - 1 ? 0.5 * std::numbers::pi
                         : m > 1               ? 0.5 * std::numbers::pi * i / (m - 1)
                                               : 0.0;
    DirectionPoint p;
    p.theta = theta;
    p.k_c = critical_wavevector_closed_form(op, theta);
    p.k_c_crossing = critical_wavevector_crossing(op, 50.0, theta);
    p.L_c = p.k_c > 0.0 ? kTwoPi / p.k_c : kInf;
    out.push_back(p);
  }
  return out;
}

std::vector<BoxMode> box_modes(const LinearizedHydrodynamics& op, double box_length,
                               int max_index) {
  if (!(box_length > 0.0)) throw std::invalid_argument("box_modes: box length must be positive");
  std::vector<BoxMode> out;
  const int lmax = op.dimension() == 2 ? 0 : max_index;
  for (int m = 0; m <= max_index; ++m) {
    for (int l = 0; l <= lmax; ++l) {
      if (m == 0 && l == 0) continue;
      BoxMode b;
      b.m = m;
      b.l = l;
      b.k = kTwoPi * std::hypot(double(m), double(l)) / box_length;
      b.theta = op.dimension() == 2 ? 0.5 * std::numbers::pi : std::atan2(double(m), double(l));
      b.k_c = critical_wavevector_closed_form(op, b.theta);
      b.L_c = b.k_c > 0.0 ? kTwoPi * std::hypot(double(m), double(l)) / b.k_c : kInf;
      b.growth_rate = growth_rate(op, b.k, b.theta);
      out.push_back(b);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const BoxMode& p, const BoxMode& q) {
    return p.growth_rate > q.growth_rate;
  });
  return out;
}

BoxMode first_unstable_box_mode(const std::vector<BoxMode>& modes) {
  if (modes.empty()) throw std::invalid_argument("first_unstable_box_mode: no box modes");
  const BoxMode* best = &modes.front();
  for (const BoxMode& b : modes) {
    if (b.L_c < best->L_c) best = &b;
  }
  return *best;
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

std::vector<AlphaCurvePoint> critical_curve_vs_alpha(double density, int points, double alpha_min,
                                                     int dimension) {
  std::vector<AlphaCurvePoint> out;
  for (int i = 0; i < points; ++i) {
    const double alpha = points > 1 ? alpha_min + (1.0 - alpha_min) * i / (points - 1) : alpha_min;
    const LinearizedHydrodynamics op =
        LinearizedHydrodynamics::steady(density, 1.0, alpha, dimension);
    const double kc = critical_wavevector_closed_form(op);
    out.push_back({alpha, kc, critical_particle_number(density, kc, dimension)});
  }
  return out;
}

std::vector<BoundaryPoint> stability_boundary(double particles, double density_min,
                                              double density_max, int points, int dimension) {
  std::vector<BoundaryPoint> out;
  for (int i = 0; i < points; ++i) {
    const double n =
        points > 1 ? density_min + (density_max - density_min) * i / (points - 1) : density_min;
    out.push_back({n, critical_alpha(n, particles, 0.005, dimension)});
  }
  return out;
}

}  // namespace granshear::theory
