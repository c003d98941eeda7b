#include "theory/enskog.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "theory/dual.hpp"

namespace granshear::theory {
namespace {

using std::sqrt;
constexpr double kPi = std::numbers::pi;

void check_state(double density, double alpha, int dimension) {
  check_dimension(dimension);
  if (!(density > 0.0) || !std::isfinite(density)) {
    std::ostringstream msg;
    msg << "Enskog coefficients: density " << density << " must be positive";
    throw std::invalid_argument(msg.str());
  }
  if (!(packing_fraction(density, dimension) < 1.0)) {
    std::ostringstream msg;
    msg << "Enskog coefficients: density " << density << " gives packing fraction "
        << packing_fraction(density, dimension) << " >= 1";
    throw std::invalid_argument(msg.str());
  }
  if (!(alpha > 0.0 && alpha <= 1.0)) {
    std::ostringstream msg;
    msg << "Enskog coefficients: coefficient of restitution " << alpha << " is outside (0, 1]";
    throw std::invalid_argument(msg.str());
  }
}

void check_temperature(double temperature) {
  if (!(temperature > 0.0) || !std::isfinite(temperature)) {
    std::ostringstream msg;
    msg << "Enskog coefficients: temperature " << temperature << " must be positive";
    throw std::invalid_argument(msg.str());
  }
}

// The starred quantities as functions of phi (any scalar type S: double or a dual number).
template <class S>
struct Reduced {
  S phi, chi, dchi_dphi, cstar, pstar, zeta_star, nu_eta_star, eta_k_star, eta_star, gamma_star,
      nu_kappa_star, kappa_k_star, kappa_star, mu_k_star, mu_star, nu_gamma_star, lambda, c_D,
      zeta_U;
};

template <class S>
Reduced<S> reduced(const S& phi, double alpha, int dim) {
  Reduced<S> r;
  const double a = alpha;
  const double ap = 1.0 + a;  // 1 + alpha
  const double am = 1.0 - a;  // 1 - alpha
  const double d = dim;
  // 2^(d-2), ..., as exact doubles (d = 3: 2, 4, 8, 128).
  const double two_dm2 = std::ldexp(1.0, dim - 2);
  const double two_dm1 = 2.0 * two_dm2;
  const double two_2dp1 = std::ldexp(1.0, 2 * dim + 1);
  r.phi = phi;

  // Contact value: Carnahan-Starling (spheres) or Henderson (disks), and its derivative.
  const S om = 1.0 - phi;
  if (dim == 3) {
    const S om3 = om * om * om;
    r.chi = (1.0 - 0.5 * phi) / om3;
    r.dchi_dphi = (2.5 - phi) / (om3 * om);
  } else {
    const S om2 = om * om;
    r.chi = (1.0 - (7.0 / 16.0) * phi) / om2;
    r.dchi_dphi = (25.0 - 7.0 * phi) / (16.0 * om2 * om);
  }
  const S dlnchi = r.dchi_dphi / r.chi;  // d ln chi / d phi
  const S phichi = phi * r.chi;

  // Sonine coefficient (independent of density); d = 3: 81 - 17 alpha + 30 alpha^2 (1 - alpha).
  const double cs =
      32.0 * am * (1.0 - 2.0 * a * a) / (9.0 + 24.0 * d + (8.0 * d - 41.0) * a + 30.0 * a * a * am);
  r.cstar = S(cs);

  // Pressure and its phi-derivative.
  r.pstar = 1.0 + two_dm2 * ap * phichi;
  const S dpstar_dphi = two_dm2 * ap * (r.chi + phi * r.dchi_dphi);

  // Cooling rate.
  r.zeta_star = ((d + 2.0) / (4.0 * d)) * (1.0 - a * a) * (1.0 + 3.0 * cs / 32.0) * r.chi;

  // Shear and bulk viscosity.
  r.nu_eta_star = (3.0 / (4.0 * d)) * (1.0 - a + 2.0 * d / 3.0) * ap * (1.0 - cs / 64.0) * r.chi;
  r.gamma_star = (two_2dp1 / (kPi * (d + 2.0))) * ap * (1.0 - cs / 32.0) * phi * phichi;
  r.eta_k_star = (1.0 - (two_dm2 / (d + 2.0)) * ap * (1.0 - 3.0 * a) * phichi) /
                 (r.nu_eta_star - 0.5 * r.zeta_star);
  r.eta_star =
      r.eta_k_star * (1.0 + (two_dm1 / (d + 2.0)) * ap * phichi) + (d / (d + 2.0)) * r.gamma_star;

  // Thermal conductivity.
  r.nu_kappa_star = (ap / d) *
                    (0.5 * (d - 1.0) + (3.0 / 16.0) * (d + 8.0) * am +
                     (4.0 + 5.0 * d - 3.0 * (4.0 - d) * a) * cs / 1024.0) *
                    r.chi;
  const double kcoll = 3.0 * two_dm2 / (d + 2.0);  // d = 3: 6/5, d = 2: 3/4
  r.kappa_k_star =
      ((d - 1.0) / d) *
      (1.0 + 0.5 * (1.0 + r.pstar) * cs +
       0.5 * kcoll * ap * ap * (2.0 * a - 1.0 + (0.5 * ap - 5.0 / (3.0 * ap)) * cs) * phichi) /
      (r.nu_kappa_star - 2.0 * r.zeta_star);
  r.kappa_star = r.kappa_k_star * (1.0 + kcoll * ap * phichi) +
                 (two_2dp1 * (d - 1.0) / ((d + 2.0) * (d + 2.0) * kPi)) * ap *
                     (1.0 + 7.0 * cs / 32.0) * phi * phichi;

  // Density-gradient heat flux (logarithmic derivative of chi in g1, g2: docs/theory.md).
  const S g1 = 1.0 + phi * dlnchi;
  const S g2 = 1.0 + 0.5 * phi * dlnchi;
  r.mu_k_star =
      2.0 *
      (g1 * r.zeta_star * r.kappa_k_star +
       ((d - 1.0) / (2.0 * d)) * (r.pstar + phi * dpstar_dphi) * cs -
       ((d - 1.0) / d) * kcoll * ap * (a * am + 0.25 * (4.0 / 3.0 + a * am) * cs) * phichi * g2) /
      (2.0 * r.nu_kappa_star - 3.0 * r.zeta_star);
  r.mu_star = r.mu_k_star * (1.0 + kcoll * ap * phichi);

  // First-order cooling coefficient zeta_U = zeta_10 + zeta_11 c_D.
  r.nu_gamma_star = (ap / 48.0) *
                    (128.0 - 96.0 * a + 15.0 * a * a - 15.0 * a * a * a +
                     (cs / 64.0) * (15.0 * a * a * a - 15.0 * a * a + 498.0 * a - 434.0)) *
                    r.chi;
  const double lambda = (3.0 / 8.0) * ap *
                        (am * (5.0 * a * a + 4.0 * a - 1.0) +
                         (cs / 12.0) * (159.0 * a + 3.0 * a * a - 19.0 - 15.0 * a * a * a));
  r.lambda = S(lambda);
  r.c_D = ((4.0 / 15.0) * lambda * phichi + (r.pstar - 1.0) * (2.0 / 3.0 - a) * cs) /
          (0.5 * r.zeta_star + r.nu_gamma_star +
           (5.0 * cs / 64.0) * (1.0 + 3.0 * cs / 64.0) * (1.0 - a * a) * r.chi);
  if (dim == 3) {
    // -(1 - alpha)(p* - 1) = -(3 2^(d-2) / d) phi chi (1 - alpha^2) at d = 3 (kept verbatim).
    r.zeta_U = -am * (r.pstar - 1.0) +
               (5.0 / 32.0) * (1.0 - a * a) * (1.0 + 3.0 * cs / 64.0) * r.chi * r.c_D;
  } else {
    r.zeta_U =
        -(3.0 * two_dm2 / d) * (1.0 - a * a) * phichi +
        (3.0 * (d + 2.0) / (32.0 * d)) * (1.0 - a * a) * (1.0 + 3.0 * cs / 64.0) * r.chi * r.c_D;
  }
  return r;
}

template <class S>
struct Dimensional {
  S chi, cstar, p, eta, gamma, kappa, mu, zeta0, zeta_U;
};

// kappa0 / eta0 = d (d + 2) / (2 (d - 1)).
double kappa0_factor(int dim) {
  return dim == 2 ? 4.0 : 3.75;
}

template <class S>
Dimensional<S> dimensional(const S& n, const S& T, double alpha, int dim) {
  const Reduced<S> r = reduced<S>(dim == 2 ? (kPi / 4.0) * n : (kPi / 6.0) * n, alpha, dim);
  const S e0 = dim == 2 ? 0.5 * sqrt(T / kPi) : (5.0 / 16.0) * sqrt(T / kPi);
  const S k0 = kappa0_factor(dim) * e0;
  const S nu0 = n * T / e0;
  Dimensional<S> c;
  c.chi = r.chi;
  c.cstar = r.cstar;
  c.p = n * T * r.pstar;
  c.eta = e0 * r.eta_star;
  c.gamma = e0 * r.gamma_star;
  c.kappa = k0 * r.kappa_star;
  c.mu = (T * k0 / n) * r.mu_star;
  c.zeta0 = nu0 * r.zeta_star;
  c.zeta_U = r.zeta_U;
  return c;
}

template <class F>
Coefficients map_coefficients(const Dimensional<Dual<2>>& c, F&& part) {
  return Coefficients{part(c.chi),   part(c.cstar), part(c.p),     part(c.eta),   part(c.gamma),
                      part(c.kappa), part(c.mu),    part(c.zeta0), part(c.zeta_U)};
}

}  // namespace

void check_dimension(int dimension) {
  if (dimension != 2 && dimension != 3) {
    std::ostringstream msg;
    msg << "Enskog coefficients: dimension " << dimension
        << " is not supported (2: hard disks, 3: hard spheres)";
    throw std::invalid_argument(msg.str());
  }
}

double eta0(double temperature, int dimension) {
  check_dimension(dimension);
  return dimension == 2 ? 0.5 * std::sqrt(temperature / kPi)
                        : (5.0 / 16.0) * std::sqrt(temperature / kPi);
}
double kappa0(double temperature, int dimension) {
  return kappa0_factor(dimension) * eta0(temperature, dimension);
}

ReducedCoefficients reduced_coefficients(double density, double alpha, int dimension) {
  check_state(density, alpha, dimension);
  const Reduced<double> r = reduced<double>(packing_fraction(density, dimension), alpha, dimension);
  return ReducedCoefficients{r.phi,        r.chi,        r.dchi_dphi,     r.cstar,
                             r.pstar,      r.zeta_star,  r.nu_eta_star,   r.eta_k_star,
                             r.eta_star,   r.gamma_star, r.nu_kappa_star, r.kappa_k_star,
                             r.kappa_star, r.mu_k_star,  r.mu_star,       r.nu_gamma_star,
                             r.lambda,     r.c_D,        r.zeta_U};
}

Coefficients enskog_coefficients(double density, double temperature, double alpha, int dimension) {
  check_state(density, alpha, dimension);
  check_temperature(temperature);
  const Dimensional<double> c = dimensional<double>(density, temperature, alpha, dimension);
  return Coefficients{c.chi, c.cstar, c.p, c.eta, c.gamma, c.kappa, c.mu, c.zeta0, c.zeta_U};
}

CoefficientsWithDerivatives enskog_coefficients_with_derivatives(double density, double temperature,
                                                                 double alpha, int dimension) {
  check_state(density, alpha, dimension);
  check_temperature(temperature);
  using D = Dual<2>;
  const Dimensional<D> c =
      dimensional<D>(D::variable(density, 0), D::variable(temperature, 1), alpha, dimension);
  CoefficientsWithDerivatives out;
  out.value = map_coefficients(c, [](const D& x) { return x.v; });
  out.d_density = map_coefficients(c, [](const D& x) { return x.d[0]; });
  out.d_temperature = map_coefficients(c, [](const D& x) { return x.d[1]; });
  return out;
}

}  // namespace granshear::theory
