#include "observables/pressure.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace granshear::observables {

double nu0(double n, double T) {
  return 16.0 / 5.0 * n * std::sqrt(std::numbers::pi * T);
}
double eta0(double T) {
  return 5.0 / 16.0 * std::sqrt(T / std::numbers::pi);
}

Sym3 pressure_tensor(const Sym3& kinetic_integral, const Sym3& virial, double volume,
                     double duration) {
  Sym3 P = kinetic_integral + virial;
  P *= 1.0 / (volume * duration);
  return P;
}

Sym3 kinetic_pressure_tensor(const Snapshot& s) {
  Sym3 K;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 V = s.peculiar(i);
    K += Sym3::outer(V, V);
  }
  K *= 1.0 / (s.L * s.L * s.L);
  return K;
}

ReducedRheology reduced_rheology(const Sym3& P, double n, double T, double shear_rate) {
  ReducedRheology r;
  const double nT = n * T;
  r.p = P.trace() / 3.0;
  r.Z = r.p / nT;
  r.a_star = shear_rate / nu0(n, T);
  r.eta_star =
      shear_rate != 0 ? -P.xy / (eta0(T) * shear_rate) : std::numeric_limits<double>::quiet_NaN();
  r.N1 = (P.xx - P.yy) / nT;
  r.N2 = (P.yy - P.zz) / nT;
  return r;
}

}  // namespace granshear::observables
