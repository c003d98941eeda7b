#pragma once
// Time integral of V V^T over a free flight of length dt, V = v - a y x_hat the peculiar velocity.
// Along a flight V_y, V_z are constant and V_x(tau) = V_x(0) - a v_y tau, so the integral is
// exact; it is the kinetic part of the pressure tensor and enters the exact energy balance
// d/dt sum V^2/2 = -a sum V_x V_y between collisions.
#include "core/vec.hpp"
#include "engine/particle.hpp"

namespace granshear {

inline Sym3 kinetic_integral(const Particle& p, double dt, double shear_rate) {
  const double vx0 = p.v.x - shear_rate * p.r.y;
  const double vy = p.v.y, vz = p.v.z;
  const double s = shear_rate * vy;                // dV_x/dt = -s
  const double ix = vx0 * dt - 0.5 * s * dt * dt;  // integral of V_x
  const double ixx = vx0 * vx0 * dt - s * vx0 * dt * dt + s * s * dt * dt * dt / 3.0;
  return {ixx, vy * vy * dt, vz * vz * dt, vy * ix, vz * ix, vy * vz * dt};
}

}  // namespace granshear
