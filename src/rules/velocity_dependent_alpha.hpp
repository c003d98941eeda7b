#pragma once
// Restitution that depends on the impact speed, alpha(v_n) = max(alpha_min, 1 - (1 - alpha0)
// (v_n / v_ref)^p): elastic in the limit of slow impacts (as for real grains), alpha0 at v_ref.
// A simple, monotone form that shows how speed-dependent laws plug into the event loop.
#include <algorithm>
#include <cmath>

#include "rules/contact.hpp"

namespace granshear {

struct VelocityDependentAlpha {
  double alpha0 = 0.7;  // restitution at the reference impact speed
  double v_ref = 1.0;   // reference impact speed
  double power = 0.2;   // exponent p (1/5 is the viscoelastic leading order)
  double alpha_min = 0.05;
  double restitution(const Contact& c) const {
    const double a = 1.0 - (1.0 - alpha0) * std::pow(c.normal_speed / v_ref, power);
    return std::clamp(a, alpha_min, 1.0);
  }
};

}  // namespace granshear
