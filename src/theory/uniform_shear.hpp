#pragma once
// The uniform shear state u0 = a y x_hat at uniform n and T, with the Navier-Stokes energy balance
//   eta(n, T) a^2 = (d/2) n zeta0(n, T) T
// (viscous heating = collisional cooling; zeta0 is the cooling rate). Hard spheres have no energy
// scale, so a is proportional to sqrt(T); the balance fixes a at a chosen T (docs/model.md section
// 3).
#include "theory/enskog.hpp"

namespace granshear::theory {

// The shear rate that balances viscous heating and collisional cooling at (n, T, alpha) in d = 2
// (disks) or d = 3 (spheres); 0 at
// alpha = 1. Throws std::invalid_argument for an invalid state (see enskog_coefficients).
double energy_balance_shear_rate(double density, double temperature, double alpha,
                                 int dimension = kDimension);

// The inverse: the temperature at which `shear_rate` is the energy-balance rate, T = (a /
// a(T=1))^2. Throws std::invalid_argument at alpha = 1 (no balance: any T is steady only at a = 0).
double energy_balance_temperature(double density, double shear_rate, double alpha,
                                  int dimension = kDimension);

}  // namespace granshear::theory
