#pragma once
// Lees-Edwards boundary of a cubic cell of side L under the flow v = a y x_hat.
//
// The image above the cell (y + L) is displaced in x by delta(t) and moves with velocity a L.
// delta(t) = gamma(t) L with the strain gamma(t) = gamma0 + a t (t in the engine's local
// time). Any representative of delta mod L is valid; the engine keeps |gamma| <= 1/2 by integer
// wraps, which is also what makes the images plain periodic in sheared coordinates
// s_x = x - gamma(t) y (the deforming-box picture used by the cell grid).
#include <array>
#include <cmath>
#include <cstdint>

#include "core/vec.hpp"

namespace granshear {

struct LeesEdwards {
  double L = 1;           // box side
  double shear_rate = 0;  // a; 0 = plain periodic cube
  double gamma0 = 0;      // strain at local time 0

  constexpr double strain(double t) const { return gamma0 + shear_rate * t; }
  constexpr double offset(double t) const { return strain(t) * L; }
  // Velocity of the image above relative to the cell (the jump of v_x at a crossing).
  constexpr double image_velocity() const { return shear_rate * L; }
  // Local time at which |gamma| reaches 1/2 (infinity without shear).
  double wrap_time() const {
    if (shear_rate == 0) return INFINITY;
    const double target = shear_rate > 0 ? 0.5 : -0.5;
    return (target - gamma0) / shear_rate;
  }
  // Offset in [0, L) at time t, the conventional value reported in outputs.
  double offset_mod_L(double t) const {
    double d = std::fmod(offset(t), L);
    return d < 0 ? d + L : d;
  }
  // Streaming velocity of the imposed profile at height y.
  constexpr double flow(double y) const { return shear_rate * y; }
};

// Minimum image of a pair separation dr = r_i - r_j and relative velocity dv = v_i - v_j at a
// common time with strain gamma. The y image is chosen first (it shifts x by the offset and v_x
// by a L); x is then chosen in sheared coordinates, which is what the cell grid uses, and z is
// plain periodic.
inline void minimum_image(Vec3& dr, Vec3& dv, const LeesEdwards& le, double gamma, double inv_L) {
  const double L = le.L;
  const double ny = round_nearest(dr.y * inv_L);
  dr.y -= ny * L;
  dr.x -= ny * gamma * L;
  dv.x -= ny * le.image_velocity();
  dr.x -= L * round_nearest((dr.x - gamma * dr.y) * inv_L);
  dr.z -= L * round_nearest(dr.z * inv_L);
}

// Put a position back in the primary cell [-L/2, L/2)^3 at a time with strain gamma. Leaving
// through y = +L/2 re-enters at y - L with x -> x - delta and v_x -> v_x - a L; the reverse
// through y = -L/2. The image counters (if given) record the crossings per axis.
inline void wrap_into_cell(Vec3& r, Vec3& v, const LeesEdwards& le, double gamma,
                           std::array<std::int32_t, 3>* image = nullptr) {
  const double L = le.L, half = 0.5 * L, inv_L = 1.0 / L;
  int ny = 0;
  if (r.y >= half) {
    ny = 1;
  } else if (r.y < -half) {
    ny = -1;
  }
  if (ny != 0) {
    r.y -= ny * L;
    r.x -= ny * gamma * L;
    v.x -= ny * le.image_velocity();
  }
  // Round to the nearest box, then settle the edge so that the result is in [-L/2, L/2).
  double kx = round_nearest(r.x * inv_L);
  double kz = round_nearest(r.z * inv_L);
  r.x -= kx * L;
  r.z -= kz * L;
  if (r.x >= half) {
    r.x -= L;
    kx += 1;
  }
  if (r.z >= half) {
    r.z -= L;
    kz += 1;
  }
  if (image) {
    (*image)[0] += static_cast<std::int32_t>(kx);
    (*image)[1] += ny;
    (*image)[2] += static_cast<std::int32_t>(kz);
  }
}

}  // namespace granshear
