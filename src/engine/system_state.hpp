#pragma once
// A complete, engine-independent description of the system at one time: what an engine starts
// from, what it hands over between stages, and what snapshots and state files carry.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.hpp"

namespace granshear {

struct SystemState {
  double L = 0;           // cubic box side
  double shear_rate = 0;  // a (velocities carry the profile a y x_hat)
  double strain = 0;      // gamma: Lees-Edwards offset delta = gamma L (any value; mod 1 matters)
  double time = 0;        // absolute simulation time
  std::uint64_t collisions = 0;
  std::vector<Vec3> r;                             // positions in [-L/2, L/2)^3
  std::vector<Vec3> v;                             // lab-frame velocities
  std::vector<std::array<std::int32_t, 3>> image;  // boundary crossings per axis
  std::vector<double> last_collision;  // absolute time of each sphere's last collision (-inf: none)
  std::vector<Vec3> omega;             // angular velocities (rough spheres; empty: none / zero)
  // Mixtures (docs/mixtures.md): per-grain diameter and mass, and a species label (-1 or empty:
  // none, e.g. a continuous size distribution). Empty for identical spheres (sigma = m = 1).
  std::vector<double> diameter;
  std::vector<double> mass;
  std::vector<std::int32_t> species;

  std::size_t size() const { return r.size(); }
};

}  // namespace granshear
