#pragma once
// Enskog transport coefficients of inelastic hard spheres (d = 3), Garzo & Dufty, Phys. Rev. E 59,
// 5895 (1999), first Sonine approximation, Carnahan-Starling contact value (THEORY.md).
// Units m = sigma = k_B = 1. Every coefficient is a function of (n, T, alpha); the n- and
// T-derivatives are exact (forward-mode automatic differentiation, theory/dual.hpp).
#include <numbers>

namespace granshear::theory {

inline constexpr int kDimension = 3;
// Random close packing, the densest state the command accepts.
inline constexpr double kRandomClosePackingFraction = 0.64;

constexpr double packing_fraction(double density) {
  return std::numbers::pi * density / 6.0;
}
constexpr double density_from_packing_fraction(double phi) {
  return 6.0 * phi / std::numbers::pi;
}

// The dimensionless (starred) quantities of THEORY.md; they depend on phi and alpha only.
struct ReducedCoefficients {
  double phi;
  double chi;        // contact value (Carnahan-Starling)
  double dchi_dphi;  // its derivative
  double cstar;      // Sonine coefficient c* = 2 a2
  double pstar;      // p / (n T)
  double zeta_star;  // cooling rate / nu0
  double nu_eta_star;
  double eta_k_star;  // kinetic part of the shear viscosity
  double eta_star;    // eta / eta0
  double gamma_star;  // gamma / eta0
  double nu_kappa_star;
  double kappa_k_star;
  double kappa_star;  // kappa / kappa0
  double mu_k_star;
  double mu_star;  // mu / (T kappa0 / n)
  double nu_gamma_star;
  double lambda;
  double c_D;
  double zeta_U;  // first-order cooling coefficient: xi^(1) = zeta_U T div u
};

// Throws std::invalid_argument unless density > 0, phi < 1 and 0 < alpha <= 1.
ReducedCoefficients reduced_coefficients(double density, double alpha);

// Dimensional coefficients at (n, T).
struct Coefficients {
  double chi;     // contact value
  double cstar;   // Sonine coefficient
  double p;       // pressure n T p*
  double eta;     // shear viscosity eta0 eta*
  double gamma;   // bulk viscosity eta0 gamma*
  double kappa;   // thermal conductivity kappa0 kappa*
  double mu;      // density-gradient heat-flux coefficient (T kappa0 / n) mu*
  double zeta0;   // zeroth-order cooling RATE nu0 zeta* (energy loss: d_t T = -zeta0 T)
  double zeta_U;  // dimensionless first-order cooling coefficient
};

// Value and exact partial derivatives: d_density at fixed T, d_temperature at fixed n.
struct CoefficientsWithDerivatives {
  Coefficients value;
  Coefficients d_density;
  Coefficients d_temperature;
};

// Throws std::invalid_argument for density <= 0, phi >= 1, temperature <= 0 or alpha outside (0,
// 1].
Coefficients enskog_coefficients(double density, double temperature, double alpha);
CoefficientsWithDerivatives enskog_coefficients_with_derivatives(double density, double temperature,
                                                                 double alpha);

// Reference scales of THEORY.md.
double eta0(double temperature);    // (5/16) sqrt(T / pi)
double kappa0(double temperature);  // (15/4) eta0

}  // namespace granshear::theory
