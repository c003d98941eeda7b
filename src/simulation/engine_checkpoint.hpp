#pragma once
// The engine's image in a checkpoint file: one layout, written and read here for the run driver
// and the soak tool, so that both restore an engine bit for bit the same way.
//
// Sections: "engine" (the scalar state: Lees-Edwards, clocks, accumulators, statistics, rebuild
// schedule), "particles", "events", "image", "last_collision", and "order" (the engine's internal
// numbering; empty if it keeps the input numbering).
// The collision rule (put_rule, get_rule): "rule" (its name in rules/registry.hpp) and
// "rule_parameters" (the values of its parameters(), in that order).
#include <string>

#include "engine/event_engine.hpp"
#include "io/checkpoint_file.hpp"
#include "rules/registry.hpp"

namespace granshear::simulation {

void put_engine_image(io::CheckpointBuilder& b, const EngineImage& img);

// Throws std::runtime_error naming `what` (the file) if the particle arrays differ in length.
EngineImage get_engine_image(const io::CheckpointReader& r, const std::string& what);

void put_rule(io::CheckpointBuilder& b, const AnyRule& rule);

// Throws std::runtime_error naming `what` if the rule is unknown to this build or its parameters
// do not match.
AnyRule get_rule(const io::CheckpointReader& r, const std::string& what);

}  // namespace granshear::simulation
