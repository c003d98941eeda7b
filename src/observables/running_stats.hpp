#pragma once
// Streaming mean and variance (Welford's update; Chan et al.'s merge), with min and max. For
// summaries of quantities whose samples are independent or whose error is not needed; for the
// standard error of a correlated time series use BlockingAccumulator (blocking.hpp).
#include <cstddef>

namespace granshear::observables {

class RunningStats {
 public:
  void add(double x);
  void merge(const RunningStats& o);
  void reset() { *this = RunningStats{}; }

  std::size_t count() const { return n_; }
  double mean() const;      // NaN when empty
  double variance() const;  // sample variance (n - 1); NaN for n < 2
  double stddev() const;
  double relative_stddev() const;  // stddev / |mean|
  double naive_std_error() const;  // stddev / sqrt(n): valid only for uncorrelated samples
  double min() const;
  double max() const;

 private:
  std::size_t n_ = 0;
  double mean_ = 0, m2_ = 0, min_ = 0, max_ = 0;
};

}  // namespace granshear::observables
