#pragma once
// Constant coefficient of normal restitution alpha in (0, 1]; alpha = 1 is elastic.
#include <array>
#include <string_view>

#include "rules/contact.hpp"
#include "rules/rule_parameter.hpp"

namespace granshear {

struct ConstantAlpha {
  double alpha = 1.0;
  constexpr double restitution(const Contact&) const { return alpha; }

  static constexpr std::string_view name = "constant";
  static constexpr bool constant_restitution = true;
  static constexpr auto parameters() {
    return std::array{RuleParameter<ConstantAlpha>{"alpha", &ConstantAlpha::alpha, 0, true, 1,
                                                   false, "coefficient of normal restitution"}};
  }
  friend bool operator==(const ConstantAlpha&, const ConstantAlpha&) = default;
};

}  // namespace granshear
