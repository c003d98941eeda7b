#pragma once
// The size-mixture engines, EventEngine<Rule, Mixture> (docs/mixtures.md), behind the compiled wall
// of walled_engine.hpp: generated once, in mixture_engine.cpp.
#include "engine/walled_engine.hpp"

namespace granshear {

template <class Rule>
using MixtureEngine = WalledEngine<Rule, Mixture>;

}  // namespace granshear
