#include "simulation/collapse_detector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <utility>

namespace granshear::simulation {

namespace {

// One significant digit, written the way a TOML file or --set takes it ("2e-4", "0.03" -> "3e-2").
std::string one_digit(double x) {
  std::string s = fmt::format("{:.0e}", x);  // "2e-04"
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mant = s.substr(0, e), exp = s.substr(e + 1);
  std::string sign;
  if (!exp.empty() && (exp[0] == '-' || exp[0] == '+')) {
    if (exp[0] == '-') sign = "-";
    exp.erase(0, 1);
  }
  exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
  if (exp == "0") return mant;
  return mant + "e" + sign + exp;
}

double round_one_digit(double x) {
  if (!(x > 0) || !std::isfinite(x)) return x;
  return std::stod(one_digit(x));
}

std::string g(double x) {
  return fmt::format("{:.3g}", x);
}

bool simple_name(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

}  // namespace

double enskog_collision_frequency(double density, double temperature, int dimension) {
  if (dimension == 2) {
    const double phi = std::numbers::pi * density / 4.0;
    const double chi = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    return 2.0 * std::sqrt(std::numbers::pi) * density * chi *
           std::sqrt(std::max(temperature, 0.0));
  }
  const double phi = std::numbers::pi * density / 6.0;
  const double chi = (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
  return 4.0 * std::sqrt(std::numbers::pi) * density * chi * std::sqrt(std::max(temperature, 0.0));
}

CollapseDetector::CollapseDetector(std::size_t n, double density, int dimension)
    : n_(n),
      density_(density),
      dimension_(dimension),
      window_(std::max<std::uint64_t>(kCollapseMinWindow, kCollapseWindowPerGrain * n)) {}

void CollapseDetector::start(std::uint64_t collisions, double time,
                             std::vector<std::uint32_t> counts, double temperature) {
  c0_ = collisions;
  t0_ = time;
  temperature0_ = temperature;
  counts0_ = std::move(counts);
  started_ = true;
}

bool CollapseDetector::due(std::uint64_t collisions) const {
  return started_ && collisions >= c0_ + window_;
}

std::optional<CollapseReport> CollapseDetector::check(std::uint64_t collisions, double time,
                                                      std::vector<std::uint32_t> counts,
                                                      double temperature, double shear_rate) {
  std::optional<CollapseReport> out;
  if (!started_ || counts.size() != counts0_.size() || counts.size() != n_ || collisions <= c0_) {
    start(collisions, time, std::move(counts), temperature);
    return out;
  }
  const std::uint64_t dc = collisions - c0_;
  const double dt = time - t0_;
  // The faster of the two ends (a cooling gas is fastest at the start): the smallest expected
  // time, so the test errs towards "healthy".
  double T = std::max(temperature0_, temperature);
  if (!std::isfinite(T)) T = std::isfinite(temperature0_) ? temperature0_ : temperature;
  const double T_eff = T + shear_rate * shear_rate;  // (a sigma)^2, sigma = 1
  const double omega = enskog_collision_frequency(density_, T_eff, dimension_);
  // Collisions per unit time of the whole gas: N omega / 2.
  const double expected = 2.0 * static_cast<double>(dc) / (static_cast<double>(n_) * omega);
  const bool time_frozen = std::isfinite(expected) && expected > 0 && std::isfinite(dt) &&
                           dt < kCollapseTimeFraction * expected;
  if (time_frozen) {
    // Collisions per grain in the window (the counters wrap; unsigned differences do not care).
    std::vector<std::pair<std::uint32_t, std::size_t>> per;
    per.reserve(n_);
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const std::uint32_t d = counts[i] - counts0_[i];
      total += d;
      if (d > 0) per.emplace_back(d, i);
    }
    std::sort(per.begin(), per.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    std::uint64_t carried = 0;
    std::size_t k = 0;
    while (k < per.size() && static_cast<double>(carried) < kCollapseShare * total) {
      carried += per[k++].first;
    }
    const std::size_t limit = std::max<std::size_t>(
        kCollapseMinGrains, static_cast<std::size_t>(kCollapseGrainFraction * n_));
    if (total > 0 && k <= limit) {
      CollapseReport r;
      r.collisions = collisions;
      r.time = time;
      r.window_collisions = dc;
      r.window_time = dt;
      r.expected_time = expected;
      r.temperature = T;
      r.mean_free_time = 1.0 / enskog_collision_frequency(density_, T_eff, dimension_);
      r.share = static_cast<double>(carried) / static_cast<double>(total);
      r.grain_count = k;
      for (std::size_t j = 0; j < std::min(k, kCollapseGrainsListed); ++j) {
        r.grains.push_back({per[j].second, per[j].first});
      }
      r.suggested_tc = round_one_digit(kSuggestedTcFraction * r.mean_free_time);
      out = r;
    }
  }
  start(collisions, time, std::move(counts), temperature);
  return out;
}

std::string collapse_message(const CollapseReport& r, const std::string& stage_name,
                             int stage_index, double current_tc, const std::string& where) {
  std::string m =
      "inelastic collapse in stage '" + stage_name + "' at t = " + g(r.time) + " (collision " +
      std::to_string(r.collisions) + "): the last " + std::to_string(r.window_collisions) +
      " collisions advanced the time by " + g(r.window_time) + " (a fraction " +
      g(r.window_time / r.expected_time) + " of the " + g(r.expected_time) +
      " they take in a homogeneous gas at T = " + g(r.temperature) + "), and " +
      std::to_string(r.grain_count) + (r.grain_count == 1 ? " grain carries " : " grains carry ") +
      std::to_string(static_cast<int>(std::lround(100 * r.share))) + "% of them: ";
  for (std::size_t j = 0; j < r.grains.size(); ++j) {
    if (j) m += ", ";
    m += "grain " + std::to_string(r.grains[j].id) + " (" + std::to_string(r.grains[j].collisions) +
         " collisions)";
  }
  if (r.grain_count > r.grains.size()) m += ", ...";
  m += ". These grains collide ever faster without the clock advancing; the run cannot go on. ";
  double tc = r.suggested_tc;
  std::string why = "about " + g(kSuggestedTcFraction) + " of the mean free time " +
                    g(r.mean_free_time) + " at this temperature";
  if (current_tc > 0) {
    if (tc <= current_tc) {
      tc = round_one_digit(10 * current_tc);
      why = "ten times the tc = " + g(current_tc) + " this stage ran with";
    }
    m += "The TC model with tc = " + g(current_tc) + " did not prevent it: increase tc to " +
         one_digit(tc) + " (" + why + ")";
  } else {
    m += "Use the TC model (collisions elastic for grains that collided less than tc ago): add "
         "`tc = " +
         one_digit(tc) + "` to stage '" + stage_name + "' (" + why + ")";
  }
  const std::string key = simple_name(stage_name) ? stage_name : std::to_string(stage_index);
  m += " and start a new run, e.g. `granshear run CONFIG --out NEWDIR --set stage." + key +
       ".tc=" + one_digit(tc) + "`.";
  if (!where.empty()) m += " " + where;
  return m;
}

}  // namespace granshear::simulation
