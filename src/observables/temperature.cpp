#include "observables/temperature.hpp"

#include <limits>

namespace granshear::observables {

KineticTemperature kinetic_temperature(const Snapshot& s, int dimension) {
  KineticTemperature out;
  const std::size_t n = s.size();
  out.N = n;
  Sym3 second;  // sum m V V^T
  // Mixtures (Snapshot::mass given): every sum weighted by the grain's mass; identical grains
  // have m = 1 (the sums are then exactly the unweighted ones).
  const bool weighted = !s.mass.empty();
  double total_mass = 0;
  for (std::size_t i = 0; i < n; ++i) {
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
