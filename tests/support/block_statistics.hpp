// The mean of independent block values and its standard error: what the statistical tests
// state their tolerances in (k standard errors of the run's own blocks).
#pragma once

#include <cmath>
#include <vector>

namespace granshear::testing {

struct MeanError {
  double mean = 0, error = 0;
};

// Needs at least two blocks; the blocks must be long against the correlation time, so that
// their means are independent.
inline MeanError mean_and_error(const std::vector<double>& x) {
  const double count = static_cast<double>(x.size());
  double sum = 0;
  for (double v : x) sum += v;
  const double mean = sum / count;
  double squares = 0;
  for (double v : x) squares += (v - mean) * (v - mean);
  return {mean, std::sqrt(squares / (count - 1) / count)};
}

}  // namespace granshear::testing
