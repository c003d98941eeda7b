#pragma once
// First time a coordinate s(tau) = s0 + b tau + c tau^2 leaves the interval [lo, hi), robust to
// round-off: a crossing only counts in the direction the coordinate is moving, so a particle that
// sits a hair outside the face it just crossed is never sent straight back.
#include <cmath>

#include "engine/pair_prediction.hpp"

namespace granshear {

// Smallest tau >= 0 at which f(tau) = c tau^2 + b tau + d crosses zero upwards (f' >= 0).
inline double first_upward_crossing(double c, double b, double d) {
  if (d >= 0) {
    // At (or, by round-off, just past) the edge: crossing now if moving up, else on the way back.
    if (b > 0) return 0;
    return (c > 0) ? -b / c : kNever;
  }
  if (c == 0) return b > 0 ? -d / b : kNever;
  const double disc = b * b - 4 * c * d;
  if (disc < 0) return kNever;  // only possible for c < 0: turns back before the edge
  if (c < 0 && b <= 0) return kNever;
  const double sq = std::sqrt(disc);
  // The upward root is (-b + sq) / (2c); written without cancellation.
  return b >= 0 ? -2 * d / (b + sq) : (-b + sq) / (2 * c);
}

struct Exit {
  double dt;  // time from now until the exit (kNever if none)
  int side;   // +1 through hi, -1 through lo
};

inline Exit interval_exit(double s0, double b, double c, double lo, double hi) {
  const double up = first_upward_crossing(c, b, s0 - hi);
  const double down = first_upward_crossing(-c, -b, lo - s0);
  return up <= down ? Exit{up, +1} : Exit{down, -1};
}

}  // namespace granshear
