#include "observables/blocking.hpp"

#include <cmath>
#include <limits>

namespace granshear::observables {

void BlockingAccumulator::add(double x) {
  for (int k = 0; k < kMaxBlockLevels; ++k) {
    Level& L = level_[static_cast<std::size_t>(k)];
    ++L.n;
    const double d = x - L.mean;
    L.mean += d / static_cast<double>(L.n);
    L.m2 += d * (x - L.mean);
    if (!L.pending) {
      L.pending = true;
      L.pending_value = x;
      return;
    }
    L.pending = false;
    x = 0.5 * (L.pending_value + x);  // a complete block of the next level
  }
}

BlockingResult BlockingAccumulator::result() const {
  BlockingResult r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Level& L0 = level_[0];
  r.n_samples = L0.n;
  if (L0.n == 0) {
    r.mean = r.variance = r.stddev = r.relative_stddev = nan;
    r.naive_std_error = r.std_error = r.std_error_error = nan;
    return r;
  }
  r.mean = L0.mean;
  if (L0.n < 2) {
    r.variance = r.stddev = r.relative_stddev = nan;
    r.naive_std_error = r.std_error = r.std_error_error = nan;
    return r;
  }
  r.variance = L0.m2 / static_cast<double>(L0.n - 1);
  r.stddev = std::sqrt(r.variance);
  r.relative_stddev = r.stddev / std::abs(r.mean);
  int nl = 0;
  for (int k = 0; k < kMaxBlockLevels; ++k) {
    const Level& L = level_[static_cast<std::size_t>(k)];
    if (L.n < 2) break;
    BlockLevel& b = r.levels[static_cast<std::size_t>(k)];
    b.block_size = std::size_t{1} << k;
    b.n_blocks = L.n;
    const double nk = static_cast<double>(L.n);
    b.std_error = std::sqrt(L.m2 / (nk - 1) / nk);
    b.std_error_error = b.std_error / std::sqrt(2.0 * (nk - 1));
    ++nl;
  }
  r.n_levels = nl;
  const double se0 = r.levels[0].std_error;
  r.naive_std_error = se0;
  // Lee et al. criterion: smallest level with B^3 > 2 n (SE_k / SE_0)^4.
  int chosen = -1;
  const double n = static_cast<double>(r.n_samples);
  for (int k = 0; k < nl; ++k) {
    const BlockLevel& b = r.levels[static_cast<std::size_t>(k)];
    const double ratio = se0 > 0 ? b.std_error / se0 : 1.0;
    const double B = static_cast<double>(b.block_size);
    if (B * B * B > 2.0 * n * ratio * ratio * ratio * ratio) {
      chosen = k;
      break;
    }
  }
  if (chosen >= 0 && r.levels[static_cast<std::size_t>(chosen)].n_blocks >= kMinPlateauBlocks) {
    r.converged = true;
  } else {
    // Fallback: the largest SE among levels that still have enough blocks.
    chosen = 0;
    for (int k = 0; k < nl; ++k) {
      const BlockLevel& b = r.levels[static_cast<std::size_t>(k)];
      if (b.n_blocks >= kMinPlateauBlocks &&
          b.std_error > r.levels[static_cast<std::size_t>(chosen)].std_error) {
        chosen = k;
      }
    }
    r.converged = false;
  }
  const BlockLevel& p = r.levels[static_cast<std::size_t>(chosen)];
  r.plateau_level = chosen;
  r.block_size = p.block_size;
  r.n_blocks = p.n_blocks;
  r.std_error = p.std_error;
  r.std_error_error = p.std_error_error;
  r.statistical_inefficiency = se0 > 0 ? (p.std_error / se0) * (p.std_error / se0) : 1.0;
  return r;
}

BlockingResult block_average(std::span<const double> x) {
  BlockingAccumulator acc;
  for (double v : x) acc.add(v);
  return acc.result();
}

}  // namespace granshear::observables
