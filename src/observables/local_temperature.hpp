#pragma once
// Temperature relative to the local, binned mean flow (docs/model.md section 2: once structure
// forms the mean flow is no longer a y).
//
// The cell is cut into B x B bins in (y, z) (B = local_flow_bins; bins span the whole cell in x,
// the flow direction, in which the flow is homogeneous). In bin b with n_b particles and mean
// peculiar velocity Vbar_b,
//   T_local = sum_b sum_{i in b} |V_i - Vbar_b|^2 / (3 (N - B_nonempty)),
// where B_nonempty counts bins with n_b >= 1. Choice of degrees of freedom: subtracting a bin's own
// mean removes exactly 3 degrees of freedom per non-empty bin (E sum_{i in b}|V_i - Vbar_b|^2 =
// 3 (n_b - 1) T for independent Maxwellian velocities, whatever n_b; a bin with one particle adds 0
// to both sums). The estimator is therefore unbiased for any occupancy; with 3 N instead it would
// be low by the factor 1 - B_nonempty / N (10 % for 10 particles per bin).
// Peculiar velocities are used before binning, so the imposed gradient a y inside a bin (width L/B
// in y) is removed exactly, not only its bin average.
// Mixtures (Snapshot::mass given, docs/mixtures.md): Vbar_b is the bin's centre-of-mass velocity
// sum m_i V_i / sum m_i and each term is weighted, m_i |V_i - Vbar_b|^2 (same degrees of freedom).
#include <cstddef>
#include <vector>

#include "core/snapshot.hpp"

namespace granshear::observables {

struct LocalTemperatureResult {
  double T = 0;  // NaN when N <= B_nonempty
  std::size_t nonempty_bins = 0;
  std::size_t degrees_of_freedom = 0;  // d (N - B_nonempty), d = 3 (2 for disks)
};

class LocalFlowTemperature {
 public:
  // dimension 2 (hard disks): 2 degrees of freedom per disk (the bins are then rows in y).
  explicit LocalFlowTemperature(int bins_per_axis, int dimension = 3);
  int bins_per_axis() const { return bins_; }
  // Two passes over the particles; no allocation.
  LocalTemperatureResult measure(const Snapshot& s);
  // The same from a snapshot in pieces (the same values bit for bit).
  LocalTemperatureResult measure(const SnapshotPieces& each);

 private:
  int bins_;
  int dimension_ = 3;
  std::vector<std::size_t> count_;
  std::vector<double> mass_;  // mixtures: the bin's total mass
  std::vector<Vec3> sum_;
};

}  // namespace granshear::observables
