#pragma once
// Reference integrator for the linear hydrodynamic equations d/dt x = M x: the propagator tests
// check exp(M t) against it.
#include "theory/linear_operator.hpp"

namespace granshear::testing {

// Classical fourth-order Runge-Kutta with `steps` equal steps over [0, t].
inline theory::Vector5c rk4(const theory::Matrix5c& m, theory::Vector5c x, double t, int steps) {
  const double h = t / steps;
  for (int i = 0; i < steps; ++i) {
    const theory::Vector5c k1 = m * x;
    const theory::Vector5c k2 = m * (x + 0.5 * h * k1);
    const theory::Vector5c k3 = m * (x + 0.5 * h * k2);
    const theory::Vector5c k4 = m * (x + h * k3);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

}  // namespace granshear::testing
