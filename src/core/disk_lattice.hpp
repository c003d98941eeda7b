#pragma once
// The 2-D starting lattices of hard disks (docs/two-dimensions.md), as numbers only: which N they
// hold and how close their disks sit. engine/initial_state.hpp builds them; the configuration
// reader (io/config.cpp) checks N and the density against them before a run starts.
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>

namespace granshear {

// Hexagonal: M_x columns by M_y rows in a square box, N = M_x M_y with M_y even (every other row
// shifted by half a column) and M_x >= 2; of the factorisations, the one whose row spacing L / M_y
// is closest (in ratio) to the ideal sqrt(3)/2 of the column spacing L / M_x. A square box holds
// no exact hexagonal lattice, so the rows are stretched or squeezed a little. Nothing if N has no
// such factorisation (N odd or N < 4).
inline std::optional<std::pair<int, int>> hexagonal_cells(std::int64_t n) {
  std::optional<std::pair<int, int>> best;
  double best_err = 0;
  for (std::int64_t my = 2; my <= n / 2; my += 2) {
    if (n % my != 0) continue;
    const std::int64_t mx = n / my;
    const double err = std::fabs(
        std::log(static_cast<double>(mx) / (static_cast<double>(my) * std::sqrt(3.0) / 2)));
    if (!best || err < best_err) {
      best = std::pair{static_cast<int>(mx), static_cast<int>(my)};
      best_err = err;
    }
  }
  return best;
}

// Nearest-neighbour distance of the hexagonal lattice of hexagonal_cells(n) in the square box of
// side L: along a row (L / M_x) or to the next row (sqrt((L / 2 M_x)^2 + (L / M_y)^2)).
inline double hexagonal_nearest(int mx, int my, double L) {
  const double bx = L / mx, by = L / my;
  return std::fmin(bx, std::sqrt(0.25 * bx * bx + by * by));
}

// Square: N = M^2 (M >= 2); M, or nothing.
inline std::optional<int> square_cells(std::int64_t n) {
  const auto m = static_cast<std::int64_t>(std::llround(std::sqrt(static_cast<double>(n))));
  if (n < 4 || m * m != n) return std::nullopt;
  return static_cast<int>(m);
}

}  // namespace granshear
