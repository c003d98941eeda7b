#pragma once
// Linear stability of uniform shear (docs/theory.md sections 3b and 4): the critical wavevector k_c
// below which the heat/clustering branch grows, the critical size N_c = n (2 pi / k_c)^d of a cubic
// (square) cell, the critical restitution alpha_c at which a cell of N particles becomes unstable,
// and the growth rate at the box wavevector 2 pi / L. By default k is along the vorticity direction
// z (d = 3); theta selects any stationary direction k = k (0, sin theta, cos theta), and in d = 2
// (disks) k is along y (theta is ignored). k_c, N_c and alpha_c do not depend on T (all rates scale
// as sqrt(T)); growth rates do.
#include <limits>
#include <vector>

#include "theory/linear_operator.hpp"
#include "theory/spectrum.hpp"

namespace granshear::theory {

// The eigenvalues of M(k) for k = k (0, sin theta, cos theta) (d = 3) or k along y (d = 2),
// from the real form of the operator, sorted by decreasing real part: d + 2 of them.
std::vector<Complex> directional_eigenvalues(const LinearizedHydrodynamics& op, double k,
                                             double theta);
// The largest real part of the spectrum at k in direction theta (theta = 0 in d = 3: the exact
// branch decomposition of theory/spectrum.hpp).
double growth_rate(const LinearizedHydrodynamics& op, double k, double theta = 0.0);

// The determinant of the operator at lambda = 0 divided by -nu k^4 (k_y != 0) or k^2 (theta = 0):
//   p_n A_T(k) - p_T A_n(k) + (4 a^2 sin^2 theta / (d n)) (p_T eta_n - p_n eta_T).
// Positive: a real root is positive (the mode grows); it vanishes at k_c(theta).
double instability_discriminant(const LinearizedHydrodynamics& op, double k, double theta = 0.0);

// Closed form from the discriminant, which is linear in k^2:
//   k_c^2 = d n (p_n A_T(0) - p_T A_n(0) + (4 a^2 sin^2 theta/(d n))(p_T eta_n - p_n eta_T))
//           / (2 (p_n kappa - p_T mu)).
// Returns 0 if no wavevector is unstable, +infinity if every one is (numerator and the
// denominator p_n kappa - p_T mu both <= 0 < ... : the Navier-Stokes description fails there).
// Throws std::invalid_argument for theta outside [0, pi/2].
double critical_wavevector_closed_form(const LinearizedHydrodynamics& op, double theta = 0.0);

// k_c from the spectrum: the wavevector at which the largest real part of the longitudinal
// eigenvalues (theta = 0, d = 3; of all eigenvalues otherwise) crosses zero, bracketed by a
// geometric scan of k in [1e-4, k_max] and refined with Boost.Math's TOMS 748 root finder. Same
// conventions for "none" (0) and "all" (+infinity).
double critical_wavevector_crossing(const LinearizedHydrodynamics& op, double k_max = 50.0,
                                    double theta = 0.0);

// Cube (d = 3) or square (d = 2) of N particles at density n: L = (N / n)^(1/d).
double box_length(double density, double particles, int dimension = kDimension);
double box_wavevector(double density, double particles, int dimension = kDimension);  // 2 pi / L
// N_c = n (2 pi / k_c)^d: +infinity for k_c = 0, 0 for k_c = +infinity.
double critical_particle_number(double density, double k_c, int dimension = kDimension);

// The largest alpha in [alpha_min, 1] at which k_c(alpha) = 2 pi / L for N particles (the cell is
// unstable just below it); NaN if the cell is stable for every alpha in [alpha_min, 1].
double critical_alpha(double density, double particles, double alpha_min = 0.005,
                      int dimension = kDimension, double theta = 0.0);

struct StabilitySummary {
  int dimension = kDimension;
  double density = 0, temperature = 0, alpha = 0, particles = 0;
  double box_length = 0;    // L = (N / n)^(1/d)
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
                                   double temperature = 1.0, int dimension = kDimension);

// k_c for `points` directions theta evenly spaced on [0, pi/2] (d = 3); one point, theta = pi/2
// (k along y), in d = 2.
struct DirectionPoint {
  double theta = 0, k_c = 0, k_c_crossing = 0;
  double L_c = 0;  // 2 pi / k_c: the smallest box side with an unstable mode in this direction
};
std::vector<DirectionPoint> critical_wavevector_vs_direction(const LinearizedHydrodynamics& op,
                                                             int points = 7);

// The stationary wavevectors of a cubic (square) box of side L, k = (2 pi / L)(0, m, l) with
// 0 <= m, l <= max_index (l = 0 in d = 2), sorted by decreasing growth rate.
struct BoxMode {
  int m = 0, l = 0;         // k_y = 2 pi m / L, k_z = 2 pi l / L
  double k = 0, theta = 0;  // |k| and its angle from z
  double k_c = 0;           // k_c(theta)
  double L_c = 0;  // 2 pi sqrt(m^2 + l^2) / k_c(theta): the box side where it turns unstable
  double growth_rate = 0;  // largest Re lambda at this k
};
std::vector<BoxMode> box_modes(const LinearizedHydrodynamics& op, double box_length,
                               int max_index = 3);
// The box mode that turns unstable first as the box grows (smallest L_c).
BoxMode first_unstable_box_mode(const std::vector<BoxMode>& modes);

// Spectra at `points` wavevectors evenly spaced on [0, k_max].
std::vector<Spectrum> dispersion(const LinearizedHydrodynamics& op, double k_max, int points);

struct AlphaCurvePoint {
  double alpha, k_c, N_c;
};
// k_c(alpha) and N_c(alpha) at `points` alphas evenly spaced on [alpha_min, 1].
std::vector<AlphaCurvePoint> critical_curve_vs_alpha(double density, int points,
                                                     double alpha_min = 0.05,
                                                     int dimension = kDimension);

struct BoundaryPoint {
  double density, alpha_c;  // alpha_c NaN: stable for every alpha at this density
};
// alpha_c(density) for a cube of N particles at `points` densities evenly spaced on
// [density_min, density_max]: the (density, alpha) stability diagram.
std::vector<BoundaryPoint> stability_boundary(double particles, double density_min,
                                              double density_max, int points,
                                              int dimension = kDimension);

}  // namespace granshear::theory
