#include "simulation/state_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/lees_edwards.hpp"

namespace granshear::simulation {

namespace {

double distance(const SystemState& s, const LeesEdwards& le, std::size_t i, std::size_t j) {
  Vec3 dr = s.r[i] - s.r[j], dv;
  minimum_image(dr, dv, le, le.gamma0, 1.0 / s.L);
  return norm(dr);
}

// Visit every pair that can be closer than one cell side (plus some farther ones), each once.
template <class F>
void for_near_pairs(const SystemState& s, F&& visit) {
  const LeesEdwards le{s.L, s.shear_rate, s.strain};
  // Cells at least one contact distance wide: the largest diameter of a mixture, else sigma = 1.
  const double dmax =
      s.diameter.empty() ? 1.0 : *std::max_element(s.diameter.begin(), s.diameter.end());
  const int M = s.diameter.empty() ? static_cast<int>(std::floor(s.L))
                                   : static_cast<int>(std::floor(s.L / dmax));
  if (M < 3) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      for (std::size_t j = i + 1; j < s.size(); ++j) visit(i, j, distance(s, le, i, j));
    }
    return;
  }
  const double w = s.L / M;
  auto cell_of = [&](double x) {
    const double c = std::floor((x + 0.5 * s.L) / w);
    if (!(c >= 0)) return 0;  // also NaN
    if (c >= M - 1) return M - 1;
    return static_cast<int>(c);
  };
  auto index = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(y) * M + static_cast<std::size_t>(z)) * M +
           static_cast<std::size_t>(x);
  };
  auto wrap = [&](int c) { return ((c % M) + M) % M; };
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(M) * M * M);
  std::vector<std::array<int, 3>> where(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    where[i] = {cell_of(s.r[i].x), cell_of(s.r[i].y), cell_of(s.r[i].z)};
    cells[index(where[i][0], where[i][1], where[i][2])].push_back(static_cast<std::int32_t>(i));
  }
  std::vector<int> xs;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto [cx, cy, cz] = where[i];
    for (int dy = -1; dy <= 1; ++dy) {
      const int yy = cy + dy;
      xs.clear();
      if (yy < 0 || yy >= M) {
        // Across the sliding boundary the images are displaced in x by the Lees-Edwards
        // offset: search the whole row (the distance is the exact minimum image anyway).
        for (int x = 0; x < M; ++x) xs.push_back(x);
      } else {
        for (int d = -1; d <= 1; ++d) xs.push_back(wrap(cx + d));
      }
      for (int x : xs) {
        for (int dz = -1; dz <= 1; ++dz) {
          for (std::int32_t j : cells[index(x, wrap(yy), wrap(cz + dz))]) {
            if (static_cast<std::size_t>(j) > i) {
              visit(i, static_cast<std::size_t>(j),
                    distance(s, le, i, static_cast<std::size_t>(j)));
            }
          }
        }
      }
    }
  }
}

}  // namespace

double min_pair_distance(const SystemState& s, std::uint64_t* pairs) {
  double best = std::numeric_limits<double>::infinity();
  std::uint64_t n = 0;
  for_near_pairs(s, [&](std::size_t, std::size_t, double d) {
    best = std::min(best, d);
    ++n;
  });
  if (pairs) *pairs = n;
  return best;
}

double min_pair_distance_all(const SystemState& s) {
  const LeesEdwards le{s.L, s.shear_rate, s.strain};
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) best = std::min(best, distance(s, le, i, j));
  }
  return best;
}

std::optional<Overlap> find_overlap(const SystemState& s, double tolerance) {
  std::optional<Overlap> worst;
  if (!s.diameter.empty()) {
    // A mixture: each pair at its own contact distance (d_i + d_j) / 2; the worst is the one
    // with the smallest ratio of distance to contact distance.
    double worst_ratio = 0;
    for_near_pairs(s, [&](std::size_t i, std::size_t j, double d) {
      const double contact = 0.5 * (s.diameter[i] + s.diameter[j]);
      const double ratio = d / contact;
      if (!(ratio >= 1.0 - tolerance) && (!worst || !(ratio >= worst_ratio))) {
        worst = Overlap{i, j, d, contact};
        worst_ratio = ratio;
      }
    });
    return worst;
  }
  for_near_pairs(s, [&](std::size_t i, std::size_t j, double d) {
    if (!(d >= 1.0 - tolerance) && (!worst || !(d >= worst->distance))) worst = Overlap{i, j, d};
  });
  return worst;
}

}  // namespace granshear::simulation
