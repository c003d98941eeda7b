#pragma once
// Enskog transport coefficients of inelastic hard spheres (d = 3) or disks (d = 2), Garzo & Dufty,
// Phys. Rev. E 59, 5895 (1999), first Sonine approximation, with the dimension d a parameter
// (docs/theory.md section 1); contact value Carnahan-Starling (d = 3) or Henderson (d = 2).
// Units m = sigma = k_B = 1. Every coefficient is a function of (n, T, alpha); the n- and
// T-derivatives are exact (forward-mode automatic differentiation, theory/dual.hpp).
#include <numbers>

namespace granshear::theory {

// The default dimension of every function below (spheres).
inline constexpr int kDimension = 3;
// Random close packing, the densest state the command accepts: spheres (d = 3) and disks (d = 2).
inline constexpr double kRandomClosePackingFraction = 0.64;
inline constexpr double kRandomClosePackingFraction2D = 0.82;

constexpr double random_close_packing_fraction(int dimension) {
  return dimension == 2 ? kRandomClosePackingFraction2D : kRandomClosePackingFraction;
}

// phi = pi n sigma^3 / 6 (d = 3), pi n sigma^2 / 4 (d = 2).
constexpr double packing_fraction(double density, int dimension = kDimension) {
  return dimension == 2 ? std::numbers::pi * density / 4.0 : std::numbers::pi * density / 6.0;
}
constexpr double density_from_packing_fraction(double phi, int dimension = kDimension) {
  return dimension == 2 ? 4.0 * phi / std::numbers::pi : 6.0 * phi / std::numbers::pi;
}

// Throws std::invalid_argument unless dimension is 2 or 3.
void check_dimension(int dimension);

// The dimensionless (starred) quantities of docs/theory.md section 1; they depend on phi and alpha
// only.
struct ReducedCoefficients {
  double phi;
  double chi;        // contact value (Carnahan-Starling, d = 3; Henderson, d = 2)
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

// Throws std::invalid_argument unless density > 0, phi < 1, 0 < alpha <= 1 and d is 2 or 3.
ReducedCoefficients reduced_coefficients(double density, double alpha, int dimension = kDimension);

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

// Throws std::invalid_argument for density <= 0, phi >= 1, temperature <= 0, alpha outside (0,
// 1] or a dimension other than 2 and 3.
Coefficients enskog_coefficients(double density, double temperature, double alpha,
                                 int dimension = kDimension);
CoefficientsWithDerivatives enskog_coefficients_with_derivatives(double density, double temperature,
                                                                 double alpha,
                                                                 int dimension = kDimension);

// Reference scales: eta0 = ((d + 2)/8) Gamma(d/2) pi^(-(d-1)/2) sqrt(T) (d = 3: (5/16) sqrt(T/pi);
// d = 2: sqrt(T/pi)/2), kappa0 = d (d + 2) / (2 (d - 1)) eta0 (d = 3: 15/4; d = 2: 4).
double eta0(double temperature, int dimension = kDimension);
double kappa0(double temperature, int dimension = kDimension);

}  // namespace granshear::theory
