#pragma once
// Shared set-ups for engine tests: melted fluids, sheared states, brute-force overlap checks.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/lees_edwards.hpp"
#include "engine/event_engine.hpp"
#include "engine/initial_state.hpp"
#include "rules/constant_alpha.hpp"

namespace granshear::testing {

// FCC at density n with Maxwell velocities at T = 1, melted elastically for `melt_per_particle`
// collisions per particle, then given the shear profile a y.
inline SystemState melted_fluid(std::int64_t n_particles, double density, double shear_rate,
                                std::uint64_t seed, double melt_per_particle = 20) {
  SystemState s = fcc_lattice(n_particles, density);
  maxwell_velocities(s, 1.0, seed);
  if (melt_per_particle > 0) {
    EventEngine<ConstantAlpha> e(s, ConstantAlpha{1.0});
    e.run(static_cast<std::uint64_t>(melt_per_particle * n_particles));
    s = e.state();
  }
  set_shear_rate(s, shear_rate);
  return s;
}

// Options of the neighbour-shell engine: skin (sigma), strain span and rebase interval (0: auto).
inline EngineOptions shell_options(double skin, double span, std::uint64_t rebase = 0) {
  EngineOptions opt;
  opt.shell_skin = skin;
  opt.shell_strain_span = span;
  opt.rebase_every_collisions = rebase;
  return opt;
}

// Hard disks (d = 2): a hexagonal lattice (N = M_x M_y) or, if `square`, a square one (N = M^2)
// at number density n (disks per sigma^2), Maxwell velocities in the plane at T = 1, melted
// elastically, then given the shear profile a y.
inline SystemState melted_disks(std::int64_t n_particles, double density, double shear_rate,
                                std::uint64_t seed, double melt_per_particle = 20,
                                bool square = false) {
  SystemState s =
      square ? square_lattice(n_particles, density) : hexagonal_lattice(n_particles, density);
  maxwell_velocities(s, 1.0, seed, 2);
  if (melt_per_particle > 0) {
    EventEngine<ConstantAlpha, SmoothDisks> e(s, ConstantAlpha{1.0});
    e.run(static_cast<std::uint64_t>(melt_per_particle * n_particles));
    s = e.state();
  }
  set_shear_rate(s, shear_rate);
  return s;
}

// Smallest pair distance (Lees-Edwards minimum image) of a synchronized state, O(N^2).
inline double min_pair_distance(const SystemState& s) {
  const LeesEdwards le{s.L, s.shear_rate, s.strain};
  double best = INFINITY;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      Vec3 dr = s.r[i] - s.r[j], dv;
      minimum_image(dr, dv, le, le.gamma0, 1.0 / s.L);
      best = std::min(best, norm(dr));
    }
  }
  return best;
}

inline Vec3 total_momentum(const SystemState& s) {
  Vec3 p;
  for (const Vec3& v : s.v) p += v;
  return p;
}

inline double peculiar_energy(const SystemState& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 V{s.v[i].x - s.shear_rate * s.r[i].y, s.v[i].y, s.v[i].z};
    e += 0.5 * norm2(V);
  }
  return e;
}

}  // namespace granshear::testing
