// The hard-disk engines (d = 2), compiled once (walled_engine.hpp says why).
#include "engine/disk_engine.hpp"

#include "engine/walled_engine_impl.hpp"

GRANSHEAR_INSTANTIATE_WALLED_ENGINES(::granshear::SmoothDisks);
