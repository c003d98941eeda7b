#pragma once
// The neighbour-shell engines for dense fluids of smooth spheres, EventEngine<Rule, SmoothSpheres,
// true> (neighbour_shells.hpp, docs/engine.md), behind the compiled wall of walled_engine.hpp:
// generated once, in shell_engine.cpp, so that the run driver's cell engines compile as before.
#include "engine/walled_engine.hpp"

namespace granshear {

template <class Rule>
using ShellEngine = WalledEngine<Rule, SmoothSpheres, true>;

}  // namespace granshear
