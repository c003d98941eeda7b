#pragma once
// Restitution that depends on the impact speed, alpha(v_n) = max(alpha_min, 1 - (1 - alpha0)
// (v_n / v_ref)^p): elastic in the limit of slow impacts (as for real grains), alpha0 at v_ref.
// A simple, monotone form that shows how speed-dependent laws plug into the event loop.
// In a configuration: rule = "velocity-dependent", alpha (alpha0), v_ref, v_exponent (p),
// alpha_min (docs/configuration.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "rules/contact.hpp"
#include "rules/rule_parameter.hpp"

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

  static constexpr std::string_view name = "velocity-dependent";
  // The theory's steady states assume one alpha for every collision (no energy-balance shear
  // rate for this rule).
  static constexpr bool constant_restitution = false;
  static constexpr auto parameters() {
    using P = RuleParameter<VelocityDependentAlpha>;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::array{
        P{"alpha", &VelocityDependentAlpha::alpha0, 0, true, 1, false,
          "restitution at the impact speed v_ref"},
        P{"v_ref", &VelocityDependentAlpha::v_ref, 0, true, inf, true, "reference impact speed"},
        P{"v_exponent", &VelocityDependentAlpha::power, 0, true, 10, false,
          "exponent p of (v_n / v_ref)^p"},
        P{"alpha_min", &VelocityDependentAlpha::alpha_min, 0, true, 1, false,
          "lower bound of the restitution (fast impacts)"}};
  }
  // A problem that no single range shows: the key and what is allowed.
  std::optional<std::pair<std::string_view, std::string>> problem() const {
    if (alpha_min > alpha0) {
      return std::pair{std::string_view("alpha_min"),
                       std::string("must be <= alpha (the restitution at v_ref)")};
    }
    return std::nullopt;
  }
  friend bool operator==(const VelocityDependentAlpha&, const VelocityDependentAlpha&) = default;
};

}  // namespace granshear
