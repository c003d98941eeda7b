#include "simulation/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>

namespace granshear::simulation {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

Progress::Progress(bool allowed)
    : interactive_(allowed && isatty(STDERR_FILENO) == 1), quiet_(!allowed) {}

void Progress::start_stage(const std::string& name, double total, bool by_time) {
  stage_ = name;
  total_ = total;
  by_time_ = by_time;
  start_ = last_ = Clock::now();
  first_ = true;
}

void Progress::update(double done, std::uint64_t collisions, double temperature) {
  if (!interactive_) return;
  const auto now = Clock::now();
  if (!first_ && now - last_ < std::chrono::milliseconds(250)) return;
  if (first_) start_collisions_ = collisions;
  first_ = false;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double rate = wall > 0 ? (collisions - start_collisions_) / wall : 0;
  const double frac = total_ > 0 ? done / total_ : 0;
  const double eta = frac > 0 && wall > 0 ? wall * (1 - frac) / frac : NAN;
  fmt::print(stderr, "\r[{}] {:>5.1f}%  {:.3g} collisions  {:.3g} coll/s  ETA {}  T = {:.4g}   ",
             stage_, 100 * frac, static_cast<double>(collisions), rate, format_duration(eta),
             temperature);
  std::fflush(stderr);
}

void Progress::finish_stage(std::uint64_t collisions, double temperature, double cpu_seconds) {
  if (quiet_) return;
  if (interactive_) fmt::print(stderr, "\r");
  fmt::print(stderr, "[{}] done: {:.4g} collisions, T = {:.5g}, {:.1f} CPU s{}\n", stage_,
             static_cast<double>(collisions), temperature, cpu_seconds,
             interactive_ ? "                    " : "");
  std::fflush(stderr);
}

}  // namespace granshear::simulation
