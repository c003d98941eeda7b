#pragma once
// The TC model of Luding & McNamara (Granular Matter 1, 113 (1998)): a collision is elastic when
// either sphere collided less than t_c ago. It bounds the collision rate of a cluster and so
// prevents inelastic collapse, at the price of a time scale t_c the physics should not depend on.
#include "rules/contact.hpp"

namespace granshear {

struct TCModel {
  double alpha = 1.0;
  double tc = 0.0;
  constexpr double restitution(const Contact& c) const {
    return (c.since_i < tc || c.since_j < tc) ? 1.0 : alpha;
  }
};

}  // namespace granshear
