// Mixture initial states (mixture_state.hpp).
#include "engine/mixture_state.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/lees_edwards.hpp"
#include "core/rng.hpp"
#include "engine/event_engine.hpp"
#include "rules/constant_alpha.hpp"

namespace granshear {

double packing_fraction(const SystemState& s) {
  double v = 0;
  if (s.diameter.empty()) {
    v = static_cast<double>(s.size());
  } else {
    for (double d : s.diameter) v += d * d * d;
  }
  return M_PI / 6.0 * v / (s.L * s.L * s.L);
}

SystemState random_placement(const std::vector<double>& diameter, const std::vector<double>& mass,
                             const std::vector<std::int32_t>& species, double L, std::uint64_t seed,
                             int tries_per_sphere) {
  const std::size_t n = diameter.size();
  if (n < 2) throw std::invalid_argument("random_placement: need at least 2 spheres");
  if (mass.size() != n) throw std::invalid_argument("random_placement: one mass per sphere");
  if (!species.empty() && species.size() != n)
    throw std::invalid_argument("random_placement: one species label per sphere");
  const double dmax = *std::max_element(diameter.begin(), diameter.end());
  if (!(L > 2 * dmax)) throw std::invalid_argument("random_placement: box smaller than 2 d_max");
  // Cells at least d_max wide: an overlapping pair sits in neighbouring cells.
  const int m = std::max(1, static_cast<int>(std::floor(L / dmax)));
  const double w = L / m;
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(m) * m * m);
  auto cell_of = [&](const Vec3& r, int a) {
    int c = static_cast<int>(std::floor((r[a] + 0.5 * L) / w));
    return std::clamp(c, 0, m - 1);
  };
  // Largest first: the small ones fill the gaps that are left.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return diameter[a] > diameter[b]; });
  SystemState s;
  s.L = L;
  s.r.assign(n, Vec3{});
  s.v.assign(n, Vec3{});
  s.image.assign(n, {0, 0, 0});
  s.diameter = diameter;
  s.mass = mass;
  s.species = species;
  Rng rng(seed);
  double placed_volume = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    bool ok = false;
    for (int attempt = 0; attempt < tries_per_sphere && !ok; ++attempt) {
      const Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
      const int c[3] = {cell_of(r, 0), cell_of(r, 1), cell_of(r, 2)};
      ok = true;
      for (int dz = -1; dz <= 1 && ok; ++dz) {
        for (int dy = -1; dy <= 1 && ok; ++dy) {
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            const int x = (c[0] + dx + m) % m, y = (c[1] + dy + m) % m, z = (c[2] + dz + m) % m;
            for (std::int32_t j : cells[(static_cast<std::size_t>(z) * m + y) * m + x]) {
              Vec3 d = r - s.r[j];
              for (int a = 0; a < 3; ++a) d[a] -= L * std::round(d[a] / L);
              const double contact = 0.5 * (diameter[i] + diameter[j]);
              if (norm2(d) < contact * contact) {
                ok = false;
                break;
              }
            }
          }
        }
      }
      if (ok) {
        s.r[i] = r;
        cells[(static_cast<std::size_t>(c[2]) * m + c[1]) * m + c[0]].push_back(
            static_cast<std::int32_t>(i));
      }
    }
    if (!ok) {
      throw std::runtime_error(
          "random_placement: no room for sphere " + std::to_string(k + 1) + " of " +
          std::to_string(n) + " after " + std::to_string(tries_per_sphere) +
          " attempts (packing fraction placed " +
          std::to_string(M_PI / 6 * placed_volume / (L * L * L)) + "); place at a lower packing");
    }
    placed_volume += diameter[i] * diameter[i] * diameter[i];
  }
  return s;
}

namespace {
double mass_of(const SystemState& s, std::size_t i) {
  return s.mass.empty() ? 1.0 : s.mass[i];
}
}  // namespace

void mixture_velocities(SystemState& s, double temperature, std::uint64_t seed) {
  const std::size_t n = s.size();
  if (n < 2) throw std::invalid_argument("mixture_velocities: need at least 2 particles");
  if (!(temperature > 0))
    throw std::invalid_argument("mixture_velocities: temperature must be > 0");
  Rng rng(seed);
  std::vector<Vec3> V(n);
  Vec3 p;
  double mtot = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double sd = 1.0 / std::sqrt(mass_of(s, i));
    V[i] = Vec3{rng.normal(), rng.normal(), rng.normal()} * sd;
    p += V[i] * mass_of(s, i);
    mtot += mass_of(s, i);
  }
  const Vec3 vcm = p * (1.0 / mtot);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    V[i] -= vcm;
    sum2 += mass_of(s, i) * norm2(V[i]);
  }
  const double scale = std::sqrt(3.0 * (n - 1) * temperature / sum2);
  s.v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.v[i] = V[i] * scale;
    s.v[i].x += s.shear_rate * s.r[i].y;
  }
}

double mixture_temperature(const SystemState& s) {
  double sum = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 V{s.v[i].x - s.shear_rate * s.r[i].y, s.v[i].y, s.v[i].z};
    sum += mass_of(s, i) * norm2(V);
  }
  return sum / (3.0 * (static_cast<double>(s.size()) - 1));
}

double species_temperature(const SystemState& s, std::int32_t species) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.species.size() != s.size() || s.species[i] != species) continue;
    const Vec3 V{s.v[i].x - s.shear_rate * s.r[i].y, s.v[i].y, s.v[i].z};
    sum += mass_of(s, i) * norm2(V);
    ++count;
  }
  return count > 0 ? sum / (3.0 * static_cast<double>(count)) : 0.0;
}

double min_gap_ratio(const SystemState& s) {
  const LeesEdwards le{s.L, s.shear_rate, s.strain};
  double best = INFINITY;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      Vec3 dr = s.r[i] - s.r[j], dv;
      minimum_image(dr, dv, le, le.gamma0, 1.0 / s.L);
      const double contact = s.diameter.empty() ? 1.0 : 0.5 * (s.diameter[i] + s.diameter[j]);
      best = std::min(best, norm(dr) / contact);
    }
  }
  return best;
}

GrowthReport grow_to_packing(SystemState& s, double target, const GrowthOptions& opt) {
  const std::size_t n = s.size();
  if (s.diameter.size() != n || s.mass.size() != n)
    throw std::invalid_argument("grow_to_packing: need a diameter and a mass per sphere");
  if (s.shear_rate != 0 || s.strain != 0)
    throw std::invalid_argument("grow_to_packing: compress without shear");
  if (!(opt.rate > 0) || !(opt.stage > 0))
    throw std::invalid_argument("grow_to_packing: rate and stage must be > 0");
  GrowthReport rep;
  rep.packing = packing_fraction(s);
  if (!(target > 0)) throw std::invalid_argument("grow_to_packing: target must be > 0");
  const std::uint64_t budget =
      static_cast<std::uint64_t>(opt.max_collisions_per_sphere * static_cast<double>(n));
  s.time = 0;
  s.collisions = 0;
  s.last_collision.clear();
  if (s.v.size() != n || mixture_temperature(s) <= 0)
    mixture_velocities(s, opt.temperature, opt.seed);
  while (rep.packing < target) {
    // This stage: diameters x (1 + stage), or what is left to the target.
    const double left = std::cbrt(target / rep.packing);
    const double grow = std::min(1.0 + opt.stage, left);
    const double duration = (grow - 1.0) / opt.rate;
    const double dmax = *std::max_element(s.diameter.begin(), s.diameter.end());
    Mixture model;
    model.growth = opt.rate;
    model.grid_diameter = dmax * grow * (1 + 1e-9);
    EventEngine<ConstantAlpha, Mixture> e(s, ConstantAlpha{1.0}, model);
    const StopReason why = e.run(budget, s.time + duration);
    rep.collisions += e.collisions() - s.collisions;
    SystemState next = e.state();
    if (why != StopReason::kTime) {
      s = next;
      rep.packing = packing_fraction(s);
      throw std::runtime_error(
          "growth: the packing fraction " + std::to_string(target) + " was not reached: " +
          std::to_string(rep.packing) + " after " + std::to_string(rep.collisions) +
          " collisions (" + std::to_string(opt.max_collisions_per_sphere) +
          " per sphere allowed); the compression jams: ask for a lower packing fraction");
    }
    // The exact stage factor (the engine's diameters carry its round-off).
    for (std::size_t i = 0; i < n; ++i) next.diameter[i] = s.diameter[i] * grow;
    s = std::move(next);
    // Restore the temperature the elastic growth collisions raised (zero momentum kept).
    const double T = mixture_temperature(s);
    const double f = std::sqrt(opt.temperature / T);
    for (Vec3& v : s.v) v *= f;
    rep.packing = grow == left ? target : packing_fraction(s);
    ++rep.stages;
  }
  // Every pair checked for small systems (larger ones: the caller may call min_gap_ratio()).
  rep.min_gap_ratio = n <= 4000 ? min_gap_ratio(s) : std::nan("");
  s.time = 0;
  s.collisions = 0;
  s.last_collision.clear();
  s.image.assign(n, {0, 0, 0});
  return rep;
}

SystemState compressed_mixture(const std::vector<double>& diameter, const std::vector<double>& mass,
                               const std::vector<std::int32_t>& species, double packing,
                               const GrowthOptions& opt, GrowthReport* report) {
  if (!(packing > 0 && packing < 1))
    throw std::invalid_argument("compressed_mixture: packing fraction must be in (0, 1)");
  double volume = 0;
  for (double d : diameter) volume += M_PI / 6.0 * d * d * d;
  const double L = std::cbrt(volume / packing);
  const double start = std::min(packing, kPlacementPacking);
  const double shrink = std::cbrt(start / packing);
  std::vector<double> d0(diameter);
  for (double& d : d0) d *= shrink;
  SystemState s = random_placement(d0, mass, species, L, opt.seed);
  mixture_velocities(s, opt.temperature, opt.seed + 1);
  GrowthReport rep;
  if (start < packing) {
    rep = grow_to_packing(s, packing, opt);
  } else {
    rep.packing = packing_fraction(s);
  }
  // The diameters asked for, exactly (the growth's product of stage factors differs from them
  // by round-off, far below any gap: min_gap_ratio() is checked by the tests).
  s.diameter = diameter;
  if (report != nullptr) *report = rep;
  return s;
}

}  // namespace granshear
