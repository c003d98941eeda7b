#pragma once
// The homogeneous cooling of rough inelastic spheres in the Maxwellian (two-temperature)
// approximation of Huthmann & Zippelius, Phys. Rev. E 56, R6275 (1997) and Luding, Huthmann,
// McNamara & Zippelius, Phys. Rev. E 58, 3416 (1998). Derived in docs/rough-spheres.md
// section 3: with eta = q (1 + beta) / (2 (1 + q)),
//   A = (1 - alpha^2)/4 + eta (1 - eta),   B = eta^2 / q,   C = (eta / q)(1 - eta / q),
//   dT_tr/dt = -G (A T_tr - B T_rot),   dT_rot/dt = +G (B T_tr - C T_rot),
// with G = 4 nu_c / 3 proportional to the collision frequency per sphere nu_c (both
// temperatures carry 3 degrees of freedom per sphere). Their ratio r = T_rot / T_tr relaxes to
// the positive root of B r^2 + (C - A) r - B = 0.
#include <cmath>

namespace granshear::theory {

struct RoughCoefficients {
  double A, B, C;
};

inline RoughCoefficients rough_coefficients(double alpha, double beta, double q) {
  const double eta = q * (1 + beta) / (2 * (1 + q));
  return {(1 - alpha * alpha) / 4 + eta * (1 - eta), eta * eta / q, eta / q * (1 - eta / q)};
}

// The ratio T_rot / T_tr of the homogeneous cooling state (infinite for beta = -1: spins are
// then never touched while the translation cools).
inline double rough_hcs_temperature_ratio(double alpha, double beta, double q) {
  const RoughCoefficients k = rough_coefficients(alpha, beta, q);
  if (k.B == 0) return INFINITY;
  const double d = k.A - k.C;
  // The positive root, written without cancellation for either sign of d.
  const double s = std::sqrt(d * d + 4 * k.B * k.B);
  return d <= 0 ? 2 * k.B / (s - d) : (s + d) / (2 * k.B);
}

}  // namespace granshear::theory
