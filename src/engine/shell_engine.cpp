// The neighbour-shell engines, compiled once (walled_engine.hpp says why).
#include "engine/shell_engine.hpp"

#include "engine/walled_engine_impl.hpp"

GRANSHEAR_INSTANTIATE_WALLED_ENGINES_OF(::granshear::SmoothSpheres, true);
