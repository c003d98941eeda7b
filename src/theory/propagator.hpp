#pragma once
// The propagator exp(M(k) t) of the linearised hydrodynamics and the transient (non-modal)
// amplification it produces. Gains are measured in thermal units: each field is divided by its
// scale (dn/n, dT/T, du/sqrt(T)), so a gain of 10 means a perturbation grew tenfold relative to
// the thermal velocity, density or temperature.
#include "theory/linear_operator.hpp"

namespace granshear::theory {

// exp(M(k) t) acting on (dn, dT, du_x, du_y, du_z). The shear block is exact,
//   exp(t [[-nu k^2, -a], [0, -nu k^2]]) = e^{-nu k^2 t} [[1, -a t], [0, 1]];
// the longitudinal block uses the scaling-and-squaring Pade exponential of its real form.
Matrix5c propagator(const LinearizedHydrodynamics& op, double k, double t);

// The same in thermal units: S exp(M t) S^{-1}, S = diag(1/n, 1/T, 1/sqrt(T) x 3).
Matrix5c scaled_propagator(const LinearizedHydrodynamics& op, double k, double t);

// Largest gain of any perturbation at time t: the largest singular value of the scaled propagator.
double gain(const LinearizedHydrodynamics& op, double k, double t);

// The u_y -> u_x response u_x(t) / u_y(0) = -a t exp(-nu k^2 t).
double lift_up_response(const LinearizedHydrodynamics& op, double k, double t);

struct TransientGain {
  double k = 0;
  // max over t > 0 of gain(t), and where. If some mode does not decay (growth rate >= 0) the gain
  // is unbounded: bounded = false, max_gain = +infinity, time_of_max = +infinity.
  bool bounded = true;
  double max_gain = 0, time_of_max = 0;
  // Initial perturbation (thermal units, unit length) that reaches max_gain at time_of_max.
  Vector5c optimal_initial;
  // u_y -> u_x: max |u_x(t) / u_y(0)| = a / (e nu k^2) at t = 1 / (nu k^2).
  double lift_up_gain = 0, lift_up_time = 0;
};

TransientGain transient_gain(const LinearizedHydrodynamics& op, double k);

}  // namespace granshear::theory
