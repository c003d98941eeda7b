#pragma once
// The TC model of Luding & McNamara (Granular Matter 1, 113 (1998)): a collision is elastic when
// either sphere collided less than t_c ago. It bounds the collision rate of a cluster and so
// prevents inelastic collapse, at the price of a time scale t_c the physics should not depend on.
#include <array>
#include <limits>
#include <string_view>

#include "rules/contact.hpp"
#include "rules/rule_parameter.hpp"

namespace granshear {

struct TCModel {
  double alpha = 1.0;
  double tc = 0.0;
  constexpr double restitution(const Contact& c) const {
    return (c.since_i < tc || c.since_j < tc) ? 1.0 : alpha;
  }

  static constexpr std::string_view name = "tc";
  static constexpr bool constant_restitution = true;
  static constexpr auto parameters() {
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::array{
        RuleParameter<TCModel>{"alpha", &TCModel::alpha, 0, true, 1, false,
                               "restitution of a collision outside t_c"},
        RuleParameter<TCModel>{"tc", &TCModel::tc, 0, true, inf, true,
                               "a collision of a grain that collided less than tc ago is elastic"}};
  }
  friend bool operator==(const TCModel&, const TCModel&) = default;
};

}  // namespace granshear
