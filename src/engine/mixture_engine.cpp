// The size-mixture engines, compiled once (walled_engine.hpp says why).
#include "engine/mixture_engine.hpp"

#include "engine/walled_engine_impl.hpp"

GRANSHEAR_INSTANTIATE_WALLED_ENGINES(::granshear::Mixture);
