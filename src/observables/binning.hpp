#pragma once
// Bin index of a coordinate in [-L/2, L/2) for `bins` equal bins (internal helper; clamps the
// round-off cases x = L/2 and x slightly below -L/2 into the end bins).
#include <cmath>

namespace granshear::observables::detail {

inline int bin_index(double x, double L, int bins) {
  const int b = static_cast<int>(std::floor((x / L + 0.5) * bins));
  return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
}

}  // namespace granshear::observables::detail
