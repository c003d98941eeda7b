#include "observables/running_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace granshear::observables {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

void RunningStats::add(double x) {
  if (n_ == 0) {
    min_ = max_ = x;
  } else {
    min_ = std::min(min_, x);
    max_ = std::max(max_, x);
  }
  ++n_;
  const double d = x - mean_;
  mean_ += d / static_cast<double>(n_);
  m2_ += d * (x - mean_);
}

void RunningStats::merge(const RunningStats& o) {
  if (o.n_ == 0) return;
  if (n_ == 0) {
    *this = o;
    return;
  }
  const double na = static_cast<double>(n_), nb = static_cast<double>(o.n_);
  const double d = o.mean_ - mean_;
  const double n = na + nb;
  mean_ += d * nb / n;
  m2_ += o.m2_ + d * d * na * nb / n;
  n_ += o.n_;
  min_ = std::min(min_, o.min_);
  max_ = std::max(max_, o.max_);
}

double RunningStats::mean() const {
  return n_ > 0 ? mean_ : kNaN;
}
double RunningStats::variance() const {
  return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : kNaN;
}
double RunningStats::stddev() const {
  return std::sqrt(variance());
}
double RunningStats::relative_stddev() const {
  return stddev() / std::abs(mean());
}
double RunningStats::naive_std_error() const {
  return stddev() / std::sqrt(static_cast<double>(n_));
}
double RunningStats::min() const {
  return n_ > 0 ? min_ : kNaN;
}
double RunningStats::max() const {
  return n_ > 0 ? max_ : kNaN;
}

}  // namespace granshear::observables
