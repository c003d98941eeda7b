#pragma once
// The rough-sphere engines, EventEngine<Rule, RoughSpheres> (docs/rough-spheres.md), behind the
// compiled wall of walled_engine.hpp: generated once, in rough_engine.cpp.
#include "engine/walled_engine.hpp"

namespace granshear {

template <class Rule>
using RoughEngine = WalledEngine<Rule, RoughSpheres>;

}  // namespace granshear
