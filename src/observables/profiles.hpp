#pragma once
// Profiles binned along y (the gradient direction) and along z (the vorticity direction).
//
// `bins` equal bins spanning [-L/2, L/2); each bin is a slab of volume L^2 (L / bins). Per bin b
// with count n_b, peculiar velocities V = v - a y x_hat, Vbar_b their bin mean:
//   density  n_b / (L^2 L / bins)
//   ux_lab   mean lab v_x (along y this shows the shear profile a y)
//   ux, uy, uz  Vbar_b (peculiar; uy, uz equal lab values)
//   T        sum_{i in b} |V_i - Vbar_b|^2 / (3 (n_b - 1)): relative to the bin's own mean flow,
//   with
//            the bin's 3 degrees of freedom removed (unbiased); the imposed gradient inside a y bin
//            is removed exactly because peculiar velocities are binned.
// Bins with n_b = 0 report NaN velocities and T; bins with n_b = 1 report NaN T.
// Mixtures (Snapshot::mass given, docs/mixtures.md): ux_lab, ux, uy, uz are the bin's
// centre-of-mass velocities (momentum / mass) and T = sum m_i |V_i - Vbar_b|^2 / (3 (n_b - 1));
// density stays the number density.
#include <cstddef>
#include <vector>

#include "core/snapshot.hpp"

namespace granshear::observables {

struct Profile {
  int axis = 1;  // 1 = y, 2 = z
  double L = 0;
  std::vector<double> center, count, density, ux_lab, ux, uy, uz, T;
  std::size_t bins() const { return center.size(); }
};

class Profiles {
 public:
  // bins >= 1; dimension 2 (hard disks): densities per area (L^2 / bins), T with 2 degrees of
  // freedom (the z profile then has one occupied bin and no meaning).
  explicit Profiles(int bins, int dimension = 3);
  // Two passes over the particles; no allocation.
  void measure(const Snapshot& s);
  // The same from a snapshot in pieces (the same values bit for bit).
  void measure(const SnapshotPieces& each);
  const Profile& along_y() const { return y_; }
  const Profile& along_z() const { return z_; }

 private:
  Profile y_, z_;
  std::vector<double> sq_y_, sq_z_;      // scratch: sum |V - Vbar|^2 per bin
  std::vector<double> mass_y_, mass_z_;  // scratch (mixtures): the mass per bin
  int dimension_ = 3;
};

}  // namespace granshear::observables
