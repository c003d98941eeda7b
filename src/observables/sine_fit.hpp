#pragma once
// Least-squares fit of f(z) = A sin(k z + phi) + c with the wavevector fixed (k = 2 pi / L by
// default; any harmonic via m), as in the study's Figure 3 (peculiar v_x against z).
//
// Linear in (b_s, b_c, c) with f = b_s sin(kz) + b_c cos(kz) + c, so it is solved exactly (3 x 3
// normal equations): A = hypot(b_s, b_c) >= 0, phi = atan2(b_c, b_s) in (-pi, pi]. The constant
// offset c is fitted by default (with_offset = true): the mean peculiar v_x of the particles is 0
// in engine states, but a sample or a bin selection need not be; with_offset = false fixes c = 0.
// residual_rms = sqrt(mean of (f_i - fit_i)^2). No allocation.
#include <cstddef>
#include <span>

#include "core/snapshot.hpp"

namespace granshear::observables {

struct SineFit {
  bool ok = false;  // false with fewer points than parameters or a singular design
  double A = 0;
  double phi = 0;
  double c = 0;
  double residual_rms = 0;
  std::size_t n_points = 0;
};

SineFit fit_sine(std::span<const double> z, std::span<const double> f, double L, int m = 1,
                 bool with_offset = true);

// The study's Figure 3 fit: f_i = peculiar v_x of every grain, z_i its z.
SineFit fit_peculiar_vx_vs_z(const Snapshot& s, int m = 1, bool with_offset = true);

}  // namespace granshear::observables
