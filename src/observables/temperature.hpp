#pragma once
// Granular temperature relative to the imposed profile a y, the kinetic temperature tensor and
// the total momentum of a Snapshot.
//
// With V_i = v_i - a y_i x_hat (peculiar velocity) and Vbar = (1/N) sum_i V_i:
//   T_ab = sum_i (V_i - Vbar)_a (V_i - Vbar)_b / (N - 1),   T = trace(T_ab) / 3,
// i.e. (3/2)(N - 1) T = sum_i |V_i - Vbar|^2 / 2 (docs/model.md section 2: N - 1 degrees of freedom
// per direction because the total peculiar momentum is fixed). The engine conserves sum_i V_i (it
// is zero from the start), so subtracting Vbar changes nothing there; it makes the N - 1 count
// exact (unbiased for any Maxwellian, whatever its mean) for states that are not zeroed.
// Mixtures (Snapshot::mass given, docs/mixtures.md): T_ab = sum_i m_i (V_i - Vbar)_a
// (V_i - Vbar)_b / (N - 1) with Vbar the centre-of-mass velocity sum m_i V_i / sum m_i, and the
// momenta and kinetic energy sum m_i v_i, sum m_i V_i, sum m_i |V_i|^2 / 2.
#include <cstddef>

#include "core/snapshot.hpp"
#include "core/vec.hpp"

namespace granshear::observables {

struct KineticTemperature {
  std::size_t N = 0;
  double T = 0;            // trace(tensor) / 3; NaN for N < 2
  Sym3 tensor;             // T_ab as above (peculiar, mean removed), N - 1 dof
  Vec3 momentum_lab;       // sum_i m_i v_i (lab frame; jumps by m a L in x at y crossings)
  Vec3 momentum_peculiar;  // sum_i m_i V_i (conserved by the dynamics)
  double kinetic_energy_peculiar = 0;  // sum_i m_i |V_i|^2 / 2 (mean not removed); m_i = 1 unless
                                       // a mixture
};

// One pass over the particles; no allocation. dimension 2 (hard disks): T = trace(tensor) / 2.
KineticTemperature kinetic_temperature(const Snapshot& s, int dimension = 3);
// The same from a snapshot in pieces (the same values bit for bit).
KineticTemperature kinetic_temperature(const SnapshotPieces& each, int dimension = 3);

}  // namespace granshear::observables
