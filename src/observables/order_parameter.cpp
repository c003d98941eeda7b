#include "observables/order_parameter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshear::observables {

BraggOrder fcc_bragg_order(const Snapshot& s) {
  if (s.r.empty()) throw std::invalid_argument("fcc_bragg_order: empty snapshot");
  return fcc_bragg_order(s.size(), one_piece(s));
}

BraggOrder fcc_bragg_order(std::size_t grains, const SnapshotPieces& each) {
  if (grains == 0) throw std::invalid_argument("fcc_bragg_order: empty snapshot");
  BraggOrder o;
  o.N = grains;
  const double n = static_cast<double>(o.N);
  o.cells = std::max(1, static_cast<int>(std::lround(std::cbrt(n / 4.0))));
  static constexpr double kSigns[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  double re[4] = {}, im[4] = {};
  std::size_t seen = 0;
  each([&](const Snapshot& s) {
    if (!(s.L > 0)) throw std::invalid_argument("fcc_bragg_order: box side must be > 0");
    const double g = 2.0 * std::numbers::pi * o.cells / s.L;
    seen += s.r.size();
    for (const Vec3& r : s.r) {
      for (int k = 0; k < 4; ++k) {
        const double phase = g * (kSigns[k][0] * r.x + kSigns[k][1] * r.y + r.z);
        re[k] += std::cos(phase);
        im[k] += std::sin(phase);
      }
    }
  });
  if (seen != grains) {
    throw std::invalid_argument("fcc_bragg_order: " + std::to_string(seen) +
                                " positions given for " + std::to_string(grains) + " grains");
  }
  for (int k = 0; k < 4; ++k) {
    o.amplitudes[k] = std::hypot(re[k], im[k]) / n;
    o.amplitude = std::max(o.amplitude, o.amplitudes[k]);
  }
  o.fluid_level = 1.0 / std::sqrt(n);
  o.threshold = std::max(kBraggCrystalMin, kBraggNoiseMultiple * o.fluid_level);
  o.crystalline = o.amplitude > o.threshold;
  return o;
}

}  // namespace granshear::observables
