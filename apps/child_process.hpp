#pragma once
// Child processes for commands that drive other granshear runs (reproduce, sweep): spawn without
// a shell, wait for any, forward stop signals so children checkpoint before the parent exits.
#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

namespace granshear::apps {

// Path of the running granshear executable (to start sub-runs with the same build).
std::filesystem::path self_executable();

// Start argv[0] with the arguments; stdout/stderr go to `log` (appended) if not empty.
pid_t spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& log = {});

struct ChildExit {
  pid_t pid = -1;  // -1: interrupted by a signal before any child ended
  int code = 0;    // exit status, or 128 + signal if the child was killed
};
// Wait for any child. Returns pid -1 if a stop signal arrived while waiting.
ChildExit wait_any_child();
// Wait at most `timeout` for any child: pid 0 if none ended in time, -1 if a stop signal arrived
// (as wait_any_child). For a parent that shows progress while its children run.
ChildExit wait_any_child_for(std::chrono::milliseconds timeout);

// SIGINT/SIGTERM recorded (no SA_RESTART, so waiting is interrupted); restored on destruction.
class ForwardingStopGuard {
 public:
  ForwardingStopGuard();
  ~ForwardingStopGuard();
  static int signal_received();  // 0 if none

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace granshear::apps
