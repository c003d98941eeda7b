// The rough-sphere engines, compiled once (walled_engine.hpp says why).
#include "engine/rough_engine.hpp"

#include "engine/walled_engine_impl.hpp"

GRANSHEAR_INSTANTIATE_WALLED_ENGINES(::granshear::RoughSpheres);
