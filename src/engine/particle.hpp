#pragma once
// The 64-byte hot record of one sphere: its state at its own local time (delayed update), the
// number of collisions it has had (for lazy invalidation of predictions) and its cell.
#include <cstdint>

#include "core/vec.hpp"

namespace granshear {

struct alignas(64) Particle {
  Vec3 r;        // position at local time t (may lie just outside the cell until advanced)
  Vec3 v;        // lab-frame velocity
  double t = 0;  // local time of r
  std::uint32_t count = 0;  // collisions so far (wraps harmlessly; only compared for equality)
  std::int32_t cell = -1;   // cell-grid index (fast engine only)

  Vec3 position_at(double time) const { return r + v * (time - t); }
};
static_assert(sizeof(Particle) == 64, "hot record must stay one cache line");

}  // namespace granshear
