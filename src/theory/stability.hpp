#pragma once
// Linear stability of uniform shear to perturbations along the vorticity direction z
// (SPEC.md section 5): the critical wavevector k_c below which the heat/clustering branch grows,
// the critical size N_c = n (2 pi / k_c)^3 of a cubic cell, the critical restitution alpha_c at
// which a cube of N particles becomes unstable, and the growth rate at the box wavevector 2 pi / L.
// k_c, N_c and alpha_c do not depend on T (all rates scale as sqrt(T)); growth rates do.
#include <limits>
#include <vector>

#include "theory/linear_operator.hpp"
#include "theory/spectrum.hpp"

namespace granshear::theory {

// p_n A_T(k) - p_T A_n(k): the determinant of the longitudinal block at lambda = 0 divided by k^2.
// Positive: the heat/clustering root is positive (the mode grows); it vanishes at k_c.
double instability_discriminant(const LinearizedHydrodynamics& op, double k);

// Closed form from the discriminant, which is linear in k^2:
//   k_c^2 = 3 n (p_n A_T(0) - p_T A_n(0)) / (2 (p_n kappa - p_T mu)).
// Returns 0 if no wavevector is unstable, +infinity if every one is (numerator and the
// denominator p_n kappa - p_T mu both <= 0 < ... : the Navier-Stokes description fails there).
double critical_wavevector_closed_form(const LinearizedHydrodynamics& op);

// k_c from the spectrum: the wavevector at which the largest real part of the longitudinal
// eigenvalues crosses zero, bracketed by a geometric scan of k in [1e-4, k_max] and refined with
// Boost.Math's TOMS 748 root finder. Same conventions for "none" (0) and "all" (+infinity).
double critical_wavevector_crossing(const LinearizedHydrodynamics& op, double k_max = 50.0);

// Cube of N particles at density n.
double box_length(double density, double particles);
double box_wavevector(double density, double particles);  // 2 pi / L
// N_c = n (2 pi / k_c)^3: +infinity for k_c = 0, 0 for k_c = +infinity.
double critical_particle_number(double density, double k_c);

// The largest alpha in [alpha_min, 1] at which k_c(alpha) = 2 pi / L for N particles (the cube is
// unstable just below it); NaN if the cube is stable for every alpha in [alpha_min, 1].
double critical_alpha(double density, double particles, double alpha_min = 0.005);

struct StabilitySummary {
  double density = 0, temperature = 0, alpha = 0, particles = 0;
  double box_length = 0;    // L = (N / n)^(1/3)
  double k_box = 0;         // 2 pi / L
  double shear_rate = 0;    // energy balance at T
  double k_c = 0;           // closed form
  double k_c_crossing = 0;  // from the eigenvalue crossing
  double N_c = 0;
  double alpha_c = std::numeric_limits<double>::quiet_NaN();
  double growth_rate = 0;  // largest Re lambda at k_box (at temperature T)
  bool unstable = false;   // growth_rate > 0
};

StabilitySummary stability_summary(double density, double alpha, double particles,
                                   double temperature = 1.0);

// Spectra at `points` wavevectors evenly spaced on [0, k_max].
std::vector<Spectrum> dispersion(const LinearizedHydrodynamics& op, double k_max, int points);

struct AlphaCurvePoint {
  double alpha, k_c, N_c;
};
// k_c(alpha) and N_c(alpha) at `points` alphas evenly spaced on [alpha_min, 1].
std::vector<AlphaCurvePoint> critical_curve_vs_alpha(double density, int points,
                                                     double alpha_min = 0.05);

struct BoundaryPoint {
  double density, alpha_c;  // alpha_c NaN: stable for every alpha at this density
};
// alpha_c(density) for a cube of N particles at `points` densities evenly spaced on
// [density_min, density_max]: the (density, alpha) stability diagram.
std::vector<BoundaryPoint> stability_boundary(double particles, double density_min,
                                              double density_max, int points);

}  // namespace granshear::theory
