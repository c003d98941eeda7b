#include "theory/uniform_shear.hpp"

#include <cmath>
#include <stdexcept>

#include "theory/enskog.hpp"

namespace granshear::theory {

double energy_balance_shear_rate(double density, double temperature, double alpha, int dimension) {
  const Coefficients c = enskog_coefficients(density, temperature, alpha, dimension);
  // eta a^2 = (d/2) n zeta0 T
  return std::sqrt(0.5 * dimension * density * c.zeta0 * temperature / c.eta);
}

double energy_balance_temperature(double density, double shear_rate, double alpha, int dimension) {
  if (alpha >= 1.0) {
    throw std::invalid_argument(
        "energy_balance_temperature: elastic spheres (alpha = 1) have no energy balance");
  }
  const double a1 = energy_balance_shear_rate(density, 1.0, alpha, dimension);
  const double ratio = shear_rate / a1;
  return ratio * ratio;
}

}  // namespace granshear::theory
