#pragma once
// Standard error of the mean of a correlated time series by blocking (Flyvbjerg & Petersen,
// J. Chem. Phys. 91, 461 (1989)).
//
// Level k replaces the series by the means of consecutive blocks of B = 2^k samples (a trailing
// incomplete block is dropped, as when pairs are averaged repeatedly). At each level
//   SE_k = sqrt(s_k^2 / n_k),  s_k^2 the sample variance of the n_k block means,
//   error of SE_k = SE_k / sqrt(2 (n_k - 1))       (Gaussian block means).
// SE_k rises with k and levels off once B exceeds the correlation time. Plateau choice (Lee,
// Conduit, Nemec, Lopez Rios & Drummond, Phys. Rev. E 83, 066706 (2011), Eq. 14; Wolff 2004): the
// smallest level with
//   B^3 > 2 n (SE_k / SE_0)^4
// (n the number of samples), which balances the bias of too-short blocks against the noise of too
// few. The estimate is `converged` when that level still has at least kMinPlateauBlocks blocks;
// otherwise the series is too short for its correlation time, and the reported error falls back
// to the largest SE_k among levels with at least kMinPlateauBlocks blocks (a lower bound; treat
// it with suspicion).
// statistical_inefficiency s = (SE / SE_0)^2 = 1 + 2 sum_t rho(t) = 2 tau_int (sample units,
// Sokal's tau_int = 1/2 + sum rho); the number of independent samples is n / s.
// The accumulator is streaming and allocation-free: O(1) memory per level, 64 levels.
#include <array>
#include <cstddef>
#include <span>

namespace granshear::observables {

inline constexpr int kMaxBlockLevels = 64;
inline constexpr std::size_t kMinPlateauBlocks = 16;

struct BlockLevel {
  std::size_t block_size = 0;
  std::size_t n_blocks = 0;
  double std_error = 0;
  double std_error_error = 0;
};

struct BlockingResult {
  std::size_t n_samples = 0;
  double mean = 0;
  double variance = 0;  // sample variance of the raw series (n - 1)
  double stddev = 0;
  double relative_stddev = 0;  // stddev / |mean|
  double naive_std_error = 0;  // SE_0
  double std_error = 0;        // plateau estimate
  double std_error_error = 0;
  std::size_t block_size = 1;  // at the plateau
  std::size_t n_blocks = 0;    // at the plateau
  int plateau_level = 0;
  bool converged = false;
  double statistical_inefficiency = 1;
  int n_levels = 0;  // levels with at least 2 blocks
  std::array<BlockLevel, kMaxBlockLevels> levels{};
};

class BlockingAccumulator {
 public:
  void add(double x);
  void reset() { *this = BlockingAccumulator{}; }
  std::size_t count() const { return level_[0].n; }
  BlockingResult result() const;

 private:
  struct Level {
    std::size_t n = 0;
    double mean = 0, m2 = 0;
    bool pending = false;
    double pending_value = 0;
  };
  std::array<Level, kMaxBlockLevels> level_{};
};

// Convenience: feeds the series through a BlockingAccumulator.
BlockingResult block_average(std::span<const double> x);

}  // namespace granshear::observables
