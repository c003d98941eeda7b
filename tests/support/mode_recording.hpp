#pragma once
// Record the Fourier-mode time series of an engine run at equal time spacing, for the mode
// analysis (analysis/mode_analysis.hpp), without going through a run directory.
//
// At a = 0 the cube is isotropic, so the same analysis applies to wavevectors along x and y:
// `directions` = 3 also records the modes of the state rotated cyclically, (x, y, z) -> (y, z, x)
// (k along the original x) and (z, x, y) (k along the original y), which triples the statistics
// of one run. Under shear only k along z (direction 0) is the geometry of the theory.
#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "analysis/mode_analysis.hpp"
#include "core/snapshot.hpp"
#include "engine/event_engine.hpp"
#include "observables/fourier_modes.hpp"
#include "observables/temperature.hpp"

namespace granshear::testing {

// Cyclic rotation of a snapshot taken at a = 0: direction 1 puts the original x on z, 2 puts y.
inline void rotate_snapshot(const Snapshot& in, int direction, Snapshot& out) {
  out = in;
  if (direction == 0) return;
  if (in.shear_rate != 0.0) throw std::invalid_argument("rotate_snapshot: only at a = 0");
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Vec3 r = in.r[i], v = in.v[i];
    if (direction == 1) {  // (x, y, z) -> (y, z, x): new z = old x
      out.r[i] = {r.y, r.z, r.x};
      out.v[i] = {v.y, v.z, v.x};
    } else {  // (x, y, z) -> (z, x, y): new z = old y
      out.r[i] = {r.z, r.x, r.y};
      out.v[i] = {v.z, v.x, v.y};
    }
  }
}

// Run `engine` for `duration` from its current time, sampling every dt (first sample at the
// current time), and return one ModeSeries per direction (modes `m`).
template <class Engine>
std::vector<analysis::ModeSeries> record_modes(Engine& engine, double duration, double dt,
                                               int directions, const std::vector<int>& m,
                                               double alpha) {
  std::vector<analysis::ModeSeries> out(static_cast<std::size_t>(directions));
  const double t0 = engine.time();
  const auto n_samples = static_cast<std::size_t>(duration / dt) + 1;
  std::vector<observables::FourierModes> fm;
  for (int d = 0; d < directions; ++d) fm.emplace_back(m);
  for (auto& s : out) {
    s.N = engine.size();
    s.box = engine.box();
    s.density = static_cast<double>(s.N) / (s.box * s.box * s.box);
    s.alpha = alpha;
    s.shear_rate = engine.shear_rate();
    s.m = m;
    s.amplitude.assign(m.size(), {});
    s.floor.assign(m.size(), {});
  }
  Snapshot snap, rot;
  for (std::size_t i = 0; i < n_samples; ++i) {
    engine.run(std::numeric_limits<std::uint64_t>::max(), t0 + static_cast<double>(i) * dt);
    engine.snapshot(snap);
    const double T = observables::kinetic_temperature(snap).T;
    for (int d = 0; d < directions; ++d) {
      rotate_snapshot(snap, d, rot);
      const auto& sets = fm[static_cast<std::size_t>(d)].measure(rot);
      analysis::ModeSeries& s = out[static_cast<std::size_t>(d)];
      s.time.push_back(snap.time);
      s.collisions.push_back(static_cast<double>(snap.collisions));
      s.T.push_back(T);
      for (std::size_t j = 0; j < sets.size(); ++j) {
        for (int f = 0; f < observables::kNumModeFields; ++f) {
          s.amplitude[j].push_back(sets[j].field[static_cast<std::size_t>(f)].value);
          s.floor[j].push_back(sets[j].field[static_cast<std::size_t>(f)].floor);
        }
      }
    }
  }
  return out;
}

}  // namespace granshear::testing
