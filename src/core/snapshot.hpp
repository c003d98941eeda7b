#pragma once
// All particles at one common time: the engine's synchronized view, what observables and
// writers consume. Positions are in the primary cell [-L/2, L/2)^3 with Lees-Edwards wraps applied.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/function_ref.hpp"
#include "core/vec.hpp"

namespace granshear {

struct Snapshot {
  double L = 0;           // cubic box side
  double shear_rate = 0;  // a
  double offset = 0;      // Lees-Edwards offset delta in [0, L)
  double time = 0;        // absolute simulation time
  std::uint64_t collisions = 0;
  std::vector<Vec3> r;  // positions
  std::vector<Vec3> v;  // lab-frame velocities
  std::vector<std::array<std::int32_t, 3>>
      image;                // periodic image counters (unwrapped = r + image L, ignoring offsets)
  std::vector<Vec3> omega;  // angular velocities (rough spheres only; empty for smooth ones)
  double inertia = 0;       // moment of inertia of one grain, q m sigma^2 / 4 (0: smooth)
  // Mixtures only (empty otherwise): per-grain diameter, mass and species label (-1: none).
  std::vector<double> diameter;
  std::vector<double> mass;
  std::vector<std::int32_t> species;

  std::size_t size() const { return r.size(); }
  double density() const { return static_cast<double>(r.size()) / (L * L * L); }
  // Peculiar velocity V = v - a y x_hat.
  Vec3 peculiar(std::size_t i) const { return {v[i].x - shear_rate * r[i].y, v[i].y, v[i].z}; }
};

// A snapshot given in pieces: each(f) calls f(piece) for consecutive pieces of its rows, in order
// (each piece a Snapshot of some rows, with the snapshot's scalars), and gives the same pieces
// every time it is called. Observables summed over the rows in order get exactly the values of
// the whole snapshot, without the whole snapshot held (60 B a grain beside the engine).
// The visitor is a FunctionRef (no allocation per sample for the observables' lambdas).
using SnapshotVisitor = FunctionRef<void(const Snapshot&)>;
using SnapshotPieces = std::function<void(SnapshotVisitor)>;

// The whole snapshot as one piece.
inline SnapshotPieces one_piece(const Snapshot& s) {
  return [&s](SnapshotVisitor f) { f(s); };
}

}  // namespace granshear
