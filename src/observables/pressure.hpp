#pragma once
// Pressure tensor and the reduced rheology of uniform shear flow.
//
// Window average from the engine's accumulators over a window of duration dt (volume V = L^3):
//   P = (K + W) / (V dt)
//   K = integral over the window of sum_i V_i V_i^T dt     (kinetic transport, peculiar velocities)
//   W = sum over collisions in the window of r_ij (x) dp_i  (collisional transfer, the virial of
//   the
//       impulses: r_ij = r_i - r_j at contact, with the Lees-Edwards image for pairs across the y
//       boundary, dp_i the impulse on i; r_ij . dp_i > 0 for repulsion)
// Instantaneous kinetic fallback (no collisional part): P_kin = sum_i V_i V_i^T / V.
//
// Reduced quantities (m = sigma = k_B = 1), with p = trace(P) / 3:
//   Z      = p / (n T)                          compressibility factor
//   a*     = a / nu0(T),  nu0 = (16/5) n sqrt(pi T)   (elastic Boltzmann collision frequency scale)
//   eta*   = -P_xy / (eta0 a),  eta0 = (5/16) sqrt(T / pi)   (dilute Boltzmann viscosity)
//   N1*    = (P_xx - P_yy) / (n T),  N2* = (P_yy - P_zz) / (n T)   normal stress differences
// eta* is NaN when a = 0.
#include "core/snapshot.hpp"
#include "core/vec.hpp"

namespace granshear::observables {

double nu0(double n, double T);  // (16/5) n sqrt(pi T)
double eta0(double T);           // (5/16) sqrt(T / pi)

Sym3 pressure_tensor(const Sym3& kinetic_integral, const Sym3& virial, double volume,
                     double duration);
Sym3 kinetic_pressure_tensor(const Snapshot& s);  // sum V V^T / L^3, no allocation

struct ReducedRheology {
  double p = 0;         // trace(P) / 3
  double Z = 0;         // p / (n T)
  double a_star = 0;    // a / nu0(T)
  double eta_star = 0;  // -P_xy / (eta0(T) a)
  double N1 = 0;        // (P_xx - P_yy) / (n T)
  double N2 = 0;        // (P_yy - P_zz) / (n T)
};

ReducedRheology reduced_rheology(const Sym3& P, double n, double T, double shear_rate);

}  // namespace granshear::observables
