#pragma once
// Crystalline order: the FCC Bragg amplitude, to tell whether the initial lattice melted.
//
//   rho_G = | (1/N) sum_j exp(i G . r_j) |
//
// at the {111} reciprocal vectors of the simple-cubic-cell FCC lattice the run starts from
// (engine/initial_state.cpp: M cells of side b = L / M per box side, N = 4 M^3), G = (2 pi / b)
// (+-1, +-1, 1): four distinct vectors (the other four are their negatives, same modulus), all
// commensurate with the periodic box. The perfect lattice gives rho_G = 1 for each, thermal
// vibrations reduce it by the Debye-Waller factor, and in a fluid rho_G is noise of rms 1/sqrt(N)
// (Rayleigh-distributed, mean sqrt(pi / (4 N))). The amplitude reported is the largest of the four.
//
// The state counts as crystalline when that amplitude exceeds
//   max(kBraggCrystalMin, kBraggNoiseMultiple / sqrt(N)):
// five noise levels (a fluid passes it with probability 4 exp(-25), i.e. never), and at least 0.3,
// well below a hot FCC crystal at the melting point (Debye-Waller factor ~ 0.5 at the Lindemann
// ratio 0.13 for this G).
#include <cstddef>
#include <span>

#include "core/snapshot.hpp"

namespace granshear::observables {

inline constexpr double kBraggCrystalMin = 0.3;
inline constexpr double kBraggNoiseMultiple = 5.0;

struct BraggOrder {
  std::size_t N = 0;
  int cells = 0;              // M: lattice cells per box side used for G
  double amplitude = 0;       // max over the four {111} vectors
  double amplitudes[4] = {};  // G = (2 pi M / L) (1,1,1), (1,-1,1), (-1,1,1), (-1,-1,1)
  double fluid_level = 0;     // 1 / sqrt(N)
  double threshold = 0;       // max(kBraggCrystalMin, kBraggNoiseMultiple / sqrt(N))
  bool crystalline = false;   // amplitude > threshold
};

// M = round((N / 4)^(1/3)) (at least 1): exact for the runs' FCC starts, the nearest FCC cell
// count for a state read from a file. Throws std::invalid_argument for an empty snapshot or L <= 0.
BraggOrder fcc_bragg_order(const Snapshot& s);
// The same for `grains` grains given in pieces (the same values bit for bit).
BraggOrder fcc_bragg_order(std::size_t grains, const SnapshotPieces& each);

}  // namespace granshear::observables
