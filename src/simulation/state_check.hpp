#pragma once
// Checks of a whole state that the engine takes for granted: no two spheres closer than sigma.
// Used on initial states read from a file (system.init_file: refused before the run starts)
// and by the soak program (tools/soak.cpp) on the running state.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "engine/system_state.hpp"

namespace granshear::simulation {

// Smallest centre distance over all pairs (Lees-Edwards minimum image at the state's strain),
// with cells of side >= sigma = 1: O(N). `pairs` (if given) receives the number of pair
// distances computed. Boxes smaller than 3 cells fall back to min_pair_distance_all.
double min_pair_distance(const SystemState& s, std::uint64_t* pairs = nullptr);
// The same over every pair, O(N^2) (the reference the cell search is tested against).
double min_pair_distance_all(const SystemState& s);

struct Overlap {
  std::size_t i = 0, j = 0;  // grain indices (rows of the state), i < j
  double distance = 0;       // centre distance, < 1 - tolerance
  double contact = 1;        // the pair's contact distance (d_i + d_j) / 2 (1: identical)
};
// The closest overlapping pair (distance < 1 - tolerance), if any; for a mixture (diameters
// given) distance < (d_i + d_j) / 2 (1 - tolerance), the pair of smallest ratio. Positions of a
// state read from a 17-digit file resolve contact to ~1e-15 L, so a tolerance of 1e-9 accepts
// touching spheres (a snapshot taken at a collision) and refuses real overlaps.
std::optional<Overlap> find_overlap(const SystemState& s, double tolerance = 1e-9);

}  // namespace granshear::simulation
