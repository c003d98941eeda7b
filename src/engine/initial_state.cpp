#include "engine/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/rng.hpp"

namespace granshear {

std::optional<int> fcc_cells(std::int64_t n) {
  if (n < 4 || n % 4 != 0) return std::nullopt;
  const auto m = static_cast<std::int64_t>(std::llround(std::cbrt(static_cast<double>(n / 4))));
  for (std::int64_t k = std::max<std::int64_t>(1, m - 1); k <= m + 1; ++k) {
    if (4 * k * k * k == n) return static_cast<int>(k);
  }
  return std::nullopt;
}

SystemState fcc_lattice(std::int64_t n, double density) {
  const auto m = fcc_cells(n);
  if (!m) throw std::invalid_argument("FCC lattice needs N = 4 M^3, got N = " + std::to_string(n));
  if (!(density > 0) || density >= std::sqrt(2.0)) {
    throw std::invalid_argument("FCC lattice needs 0 < density < sqrt(2) (close packing), got " +
                                std::to_string(density));
  }
  SystemState s;
  s.L = std::cbrt(static_cast<double>(n) / density);
  const double b = s.L / *m;
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  s.r.reserve(n);
  for (int ix = 0; ix < *m; ++ix) {
    for (int iy = 0; iy < *m; ++iy) {
      for (int iz = 0; iz < *m; ++iz) {
        for (const auto& e : basis) {
          s.r.push_back({-0.5 * s.L + b * (ix + e[0] + 0.25), -0.5 * s.L + b * (iy + e[1] + 0.25),
                         -0.5 * s.L + b * (iz + e[2] + 0.25)});
        }
      }
    }
  }
  s.v.assign(n, Vec3{});
  s.image.assign(n, {0, 0, 0});
  return s;
}

SystemState hexagonal_lattice(std::int64_t n, double density) {
  const auto m = hexagonal_cells(n);
  if (!m) {
    throw std::invalid_argument(
        "hexagonal lattice needs N = M_x M_y with M_y even and M_x >= 2, "
        "got N = " +
        std::to_string(n));
  }
  if (!(density > 0)) {
    throw std::invalid_argument("hexagonal lattice needs a density > 0, got " +
                                std::to_string(density));
  }
  const auto [mx, my] = *m;
  SystemState s;
  s.L = std::sqrt(static_cast<double>(n) / density);
  const double bx = s.L / mx, by = s.L / my;
  const double nearest = hexagonal_nearest(mx, my, s.L);
  if (!(nearest > 1.0)) {
    throw std::invalid_argument("hexagonal lattice of N = " + std::to_string(n) + " (" +
                                std::to_string(mx) + " x " + std::to_string(my) + ") at density " +
                                std::to_string(density) + " would overlap (nearest distance " +
                                std::to_string(nearest) + " sigma)");
  }
  s.r.reserve(n);
  for (int iy = 0; iy < my; ++iy) {
    for (int ix = 0; ix < mx; ++ix) {
      const double shift = (iy % 2 == 1) ? 0.5 : 0.0;
      s.r.push_back({-0.5 * s.L + bx * (ix + shift + 0.25), -0.5 * s.L + by * (iy + 0.25), 0.0});
    }
  }
  s.v.assign(n, Vec3{});
  s.image.assign(n, {0, 0, 0});
  return s;
}

SystemState square_lattice(std::int64_t n, double density) {
  const std::optional<int> m = square_cells(n);
  if (!m) {
    throw std::invalid_argument("square lattice needs N = M^2 (M >= 2), got N = " +
                                std::to_string(n));
  }
  if (!(density > 0) || density >= 1.0) {
    throw std::invalid_argument("square lattice needs 0 < density < 1 (disks touching), got " +
                                std::to_string(density));
  }
  SystemState s;
  s.L = std::sqrt(static_cast<double>(n) / density);
  const double b = s.L / *m;
  s.r.reserve(n);
  for (int iy = 0; iy < *m; ++iy) {
    for (int ix = 0; ix < *m; ++ix) {
      s.r.push_back({-0.5 * s.L + b * (ix + 0.25), -0.5 * s.L + b * (iy + 0.25), 0.0});
    }
  }
  s.v.assign(n, Vec3{});
  s.image.assign(n, {0, 0, 0});
  return s;
}

void maxwell_velocities(SystemState& s, double temperature, std::uint64_t seed, int dimension) {
  if (dimension != 2 && dimension != 3) {
    throw std::invalid_argument("maxwell_velocities: dimension must be 2 or 3, got " +
                                std::to_string(dimension));
  }
  const std::size_t n = s.size();
  if (n < 2) throw std::invalid_argument("maxwell_velocities: need at least 2 particles");
  if (!(temperature > 0))
    throw std::invalid_argument("maxwell_velocities: temperature must be > 0");
  Rng rng(seed);
  std::vector<Vec3> V(n);
  Vec3 mean;
  for (auto& u : V) {
    if (dimension == 2) {
      const double ux = rng.normal();
      u = {ux, rng.normal(), 0.0};
    } else {
      u = {rng.normal(), rng.normal(), rng.normal()};
    }
    mean += u;
  }
  mean *= 1.0 / static_cast<double>(n);
  double sum2 = 0;
  for (auto& u : V) {
    u -= mean;
    sum2 += norm2(u);
  }
  const double dof = dimension == 2 ? 2.0 : 3.0;  // directions
  const double scale = std::sqrt(dof * (n - 1) * temperature / sum2);
  s.v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.v[i] = V[i] * scale;
    s.v[i].x += s.shear_rate * s.r[i].y;
  }
}

void maxwell_spins(SystemState& s, double rotational_temperature, double inertia,
                   std::uint64_t seed) {
  const std::size_t n = s.size();
  if (n < 1) throw std::invalid_argument("maxwell_spins: no particles");
  if (!(inertia > 0)) throw std::invalid_argument("maxwell_spins: inertia must be > 0");
  if (!(rotational_temperature >= 0))
    throw std::invalid_argument("maxwell_spins: rotational temperature must be >= 0");
  s.omega.assign(n, Vec3{});
  if (rotational_temperature == 0) return;
  Rng rng(seed ^ 0x9e3779b97f4a7c15ull);
  double sum2 = 0;
  for (auto& w : s.omega) {
    w = {rng.normal(), rng.normal(), rng.normal()};
    sum2 += norm2(w);
  }
  const double scale =
      std::sqrt(3.0 * static_cast<double>(n) * rotational_temperature / (inertia * sum2));
  for (auto& w : s.omega) w *= scale;
}

double spin_temperature(const SystemState& s, double inertia) {
  if (s.omega.empty()) return 0;
  double sum2 = 0;
  for (const Vec3& w : s.omega) sum2 += norm2(w);
  return inertia * sum2 / (3.0 * static_cast<double>(s.omega.size()));
}

void set_shear_rate(SystemState& s, double a) {
  const double da = a - s.shear_rate;
  for (std::size_t i = 0; i < s.size(); ++i) s.v[i].x += da * s.r[i].y;
  s.shear_rate = a;
}

double profile_temperature(const SystemState& s, int dimension) {
  double sum2 = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 V{s.v[i].x - s.shear_rate * s.r[i].y, s.v[i].y, s.v[i].z};
    sum2 += norm2(V);
  }
  const double dof = dimension == 2 ? 2.0 : 3.0;  // directions
  return sum2 / (dof * (static_cast<double>(s.size()) - 1));
}

}  // namespace granshear
