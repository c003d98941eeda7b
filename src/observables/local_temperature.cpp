#include "observables/local_temperature.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "observables/binning.hpp"

namespace granshear::observables {

LocalFlowTemperature::LocalFlowTemperature(int bins_per_axis, int dimension)
    : bins_(bins_per_axis), dimension_(dimension) {
  if (bins_per_axis < 1) throw std::invalid_argument("local_flow_bins must be >= 1");
  if (dimension != 2 && dimension != 3) {
    throw std::invalid_argument("local temperature: dimension must be 2 or 3");
  }
  const std::size_t nb = static_cast<std::size_t>(bins_) * static_cast<std::size_t>(bins_);
  count_.assign(nb, 0);
  sum_.assign(nb, Vec3{});
  mass_.assign(nb, 0.0);
}

LocalTemperatureResult LocalFlowTemperature::measure(const Snapshot& s) {
  return measure(one_piece(s));
}

LocalTemperatureResult LocalFlowTemperature::measure(const SnapshotPieces& each) {
  std::fill(count_.begin(), count_.end(), 0);
  std::fill(sum_.begin(), sum_.end(), Vec3{});
  std::size_t n = 0;
  const auto bin_of = [&](const Snapshot& s, std::size_t i) {
    return static_cast<std::size_t>(detail::bin_index(s.r[i].y, s.L, bins_)) *
               static_cast<std::size_t>(bins_) +
           static_cast<std::size_t>(detail::bin_index(s.r[i].z, s.L, bins_));
  };
  bool weighted = false;  // a mixture: centre-of-mass velocities
  bool first = true;
  each([&](const Snapshot& s) {
    weighted = !s.mass.empty();
    if (weighted && first) std::fill(mass_.begin(), mass_.end(), 0.0);
    first = false;
    n += s.size();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::size_t b = bin_of(s, i);
      ++count_[b];
      if (weighted) {
        sum_[b] += s.mass[i] * s.peculiar(i);
        mass_[b] += s.mass[i];
      } else {
        sum_[b] += s.peculiar(i);
      }
    }
  });
  LocalTemperatureResult out;
  for (std::size_t b = 0; b < count_.size(); ++b) {
    if (count_[b] > 0) {
      ++out.nonempty_bins;
      // now the bin mean
      sum_[b] *= 1.0 / (weighted ? mass_[b] : static_cast<double>(count_[b]));
    }
  }
  double sq = 0;
  each([&](const Snapshot& s) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double d2 = norm2(s.peculiar(i) - sum_[bin_of(s, i)]);
      sq += weighted ? s.mass[i] * d2 : d2;
    }
  });
  if (n <= out.nonempty_bins) {
    out.T = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.degrees_of_freedom = static_cast<std::size_t>(dimension_) * (n - out.nonempty_bins);
  out.T = sq / static_cast<double>(out.degrees_of_freedom);
  return out;
}

}  // namespace granshear::observables
