#include "observables/temperature.hpp"

#include <limits>

namespace granshear::observables {

KineticTemperature kinetic_temperature(const Snapshot& s, int dimension) {
  return kinetic_temperature(one_piece(s), dimension);
}

KineticTemperature kinetic_temperature(const SnapshotPieces& each, int dimension) {
  KineticTemperature out;
  std::size_t n = 0;
  Sym3 second;  // sum m V V^T
  // Mixtures (Snapshot::mass given): every sum weighted by the grain's mass; identical grains
  // have m = 1 (the sums are then exactly the unweighted ones).
  bool weighted = false;
  double total_mass = 0;
  each([&](const Snapshot& s) {
    n += s.size();
    weighted = !s.mass.empty();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 V = s.peculiar(i);
      if (weighted) {
        const double m = s.mass[i];
        out.momentum_lab += m * s.v[i];
        out.momentum_peculiar += m * V;
        second += m * Sym3::outer(V, V);
        total_mass += m;
      } else {
        out.momentum_lab += s.v[i];
        out.momentum_peculiar += V;
        second += Sym3::outer(V, V);
      }
    }
  });
  out.N = n;
  out.kinetic_energy_peculiar = 0.5 * second.trace();
  if (n < 2) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.T = nan;
    out.tensor = Sym3{nan, nan, nan, nan, nan, nan};
    return out;
  }
  // sum (V - Vbar)(V - Vbar)^T = sum V V^T - P P^T / N; the subtraction is benign because the
  // peculiar momentum is zero up to round-off in engine states.
  const Vec3& P = out.momentum_peculiar;
  Sym3 centred =
      second - (1.0 / (weighted ? total_mass : static_cast<double>(n))) * Sym3::outer(P, P);
  centred *= 1.0 / static_cast<double>(n - 1);
  out.tensor = centred;
  out.T = centred.trace() / (dimension == 2 ? 2.0 : 3.0);
  return out;
}

}  // namespace granshear::observables
