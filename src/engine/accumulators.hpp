#pragma once
// Running sums the engine keeps exactly, from which windowed observables are differences.
#include <cstdint>

#include "core/vec.hpp"

namespace granshear {

struct Accumulators {
  std::uint64_t collisions = 0;
  double energy_loss = 0;  // sum over collisions of (1/4)(1 - alpha^2)(q.v_ij)^2
  Sym3 virial;             // sum over collisions of r_ij (x) dp_i (collisional stress x V x dt)
  Sym3 kinetic;            // sum over spheres of the time integral of V V^T (peculiar)
  double time = 0;         // absolute time these sums refer to
};

// The sums over a window: later minus earlier (time becomes the window's duration).
inline Accumulators operator-(const Accumulators& later, const Accumulators& earlier) {
  Accumulators w;
  w.collisions = later.collisions - earlier.collisions;
  w.energy_loss = later.energy_loss - earlier.energy_loss;
  w.virial = later.virial - earlier.virial;
  w.kinetic = later.kinetic - earlier.kinetic;
  w.time = later.time - earlier.time;
  return w;
}

struct EngineStats {
  std::uint64_t events = 0;      // everything popped from the queue
  std::uint64_t collisions = 0;  // valid collision events
  std::uint64_t stale = 0;       // collision predictions invalidated by a partner's collision
  std::uint64_t crossings = 0;   // cell crossings
  std::uint64_t rebuilds = 0;    // strain wraps / time rebasing (full re-binning and prediction)
  std::uint64_t pair_tests = 0;  // calls of the contact-time kernel
  std::uint64_t promoted = 0;    // stale events answered by the second-best candidate
};

}  // namespace granshear
