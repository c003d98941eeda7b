#pragma once
// The engine's image in a checkpoint file: one layout, written and read here for the run driver
// and the soak tool, so that both restore an engine bit for bit the same way.
//
// Sections: "engine" (the scalar state: Lees-Edwards, clocks, accumulators, statistics, rebuild
// schedule), "particles", "events", "image", "last_collision", and "order" (the engine's internal
// numbering; empty if it keeps the input numbering). The neighbour-shell engine adds "shells"
// (its skin, strain span and the lists' checksum), "shell_centre" and "shell_built"; a checkpoint
// without them was written by the cell engine (image_has_shells()).
// The collision rule (put_rule, get_rule): "rule" (its name in rules/registry.hpp) and
// "rule_parameters" (the values of its parameters(), in that order).
#include <cstddef>
#include <functional>
#include <string>

#include "engine/event_engine.hpp"
#include "io/checkpoint_file.hpp"
#include "rules/registry.hpp"

namespace granshear::simulation {

void put_engine_image(io::CheckpointBuilder& b, const EngineImage& img);

// A piece of an engine's image: EventEngine::image(begin, end, parts).
using EngineImagePiece =
    std::function<EngineImage(std::size_t begin, std::size_t end, unsigned parts)>;
// Grains per piece when streaming (a piece of particles is 1 MiB).
inline constexpr std::size_t kImagePieceRows = 16384;

// The image of an engine of `n` grains streamed into `w` a piece at a time: the same sections
// and bytes as put_engine_image(b, engine.image()), without the engine's state copied whole
// (136 B a grain, more than half of what the engine itself holds).
void put_engine_image(io::CheckpointWriter& w, std::size_t n, const EngineImagePiece& piece,
                      std::size_t rows = kImagePieceRows);

// Whether the image (or checkpoint) was written by the neighbour-shell engine.
inline bool image_has_shells(const EngineImage& img) {
  return !img.shell_centre.empty();
}

// Throws std::runtime_error naming `what` (the file) if the particle arrays differ in length.
EngineImage get_engine_image(const io::CheckpointReader& r, const std::string& what);

// The same image as get_engine_image, checked the same way, but read from the file a piece of
// `rows` grains at a time when an engine is built from it (EventEngine(EngineImagePieces)). The
// result holds a copy of `r` (cheap for a reader of a file: its open file is shared).
EngineImagePieces get_engine_image_pieces(const io::CheckpointReader& r, const std::string& what,
                                          std::size_t rows = kImagePieceRows);

void put_rule(io::CheckpointBuilder& b, const AnyRule& rule);
void put_rule(io::CheckpointWriter& w, const AnyRule& rule);

// Throws std::runtime_error naming `what` if the rule is unknown to this build or its parameters
// do not match.
AnyRule get_rule(const io::CheckpointReader& r, const std::string& what);

}  // namespace granshear::simulation
