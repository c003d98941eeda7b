#pragma once
// Progress of a long run on an interactive terminal: one line rewritten in place with the stage,
// collisions done, rate, ETA and the current temperature. Silent when disabled (--quiet or not a
// terminal); then one summary line per stage is printed instead.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace granshear::simulation {

class Progress {
 public:
  // Enabled when `allowed` and stderr is a terminal.
  explicit Progress(bool allowed);
  bool interactive() const { return interactive_; }

  void start_stage(const std::string& name, double total, bool by_time);
  // done/total in collisions (or time units for a stage run by time).
  void update(double done, std::uint64_t collisions, double temperature);
  // Final line for the stage (always printed unless quiet).
  void finish_stage(std::uint64_t collisions, double temperature, double cpu_seconds);
  void set_quiet(bool q) { quiet_ = q; }

 private:
  using Clock = std::chrono::steady_clock;
  bool interactive_ = false, quiet_ = false, by_time_ = false;
  std::string stage_;
  double total_ = 0;
  Clock::time_point start_, last_;
  std::uint64_t start_collisions_ = 0;
  bool first_ = true;
};

std::string format_duration(double seconds);

}  // namespace granshear::simulation
