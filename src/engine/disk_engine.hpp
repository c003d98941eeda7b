#pragma once
// The hard-disk engines (d = 2), EventEngine<Rule, SmoothDisks> (docs/two-dimensions.md), behind
// the compiled wall of walled_engine.hpp: generated once, in disk_engine.cpp.
#include "engine/walled_engine.hpp"

namespace granshear {

template <class Rule>
using DiskEngine = WalledEngine<Rule, SmoothDisks>;

}  // namespace granshear
