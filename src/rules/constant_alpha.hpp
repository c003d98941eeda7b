#pragma once
// Constant coefficient of normal restitution alpha in (0, 1]; alpha = 1 is elastic.
#include "rules/contact.hpp"

namespace granshear {

struct ConstantAlpha {
  double alpha = 1.0;
  constexpr double restitution(const Contact&) const { return alpha; }
};

}  // namespace granshear
