#pragma once
// The one way granshear starts other programs (sub-runs of reproduce, snakemake for sweep, the
// Python figures): posix_spawn without a shell (arguments passed as they are), wait for one or
// any child, forward stop signals so children checkpoint before the parent exits.
#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

namespace granshear::apps {

// Path of the running granshear executable (to start sub-runs with the same build).
std::filesystem::path self_executable();

struct SpawnOptions {
  std::filesystem::path log;             // if not empty: stdout and stderr appended to it
  bool own_process_group = false;        // a group of its own: one killpg reaches its children
  bool search_path = false;              // a bare argv[0] ("python3") is looked up in PATH
  std::vector<std::string> environment;  // if not empty: the child's whole environment
};

// Start argv[0] with the arguments (our stdout/stderr are flushed first). Throws
// std::runtime_error naming the program if it cannot be started.
pid_t spawn_process(const std::vector<std::string>& argv, const SpawnOptions& options);
// The same with stdout/stderr going to `log` (appended) if not empty.
pid_t spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& log = {});

// Wait for one child (through EINTR): its exit status, or 128 + signal if it was killed.
int wait_process(pid_t pid);

// Run argv in a process group of its own and wait for it; SIGINT / SIGTERM meanwhile are
// forwarded to that group once (the children checkpoint), and 128 + that signal is returned.
// Otherwise the exit status as wait_process. Throws as spawn_process.
int run_forwarding_stop_signals(const std::vector<std::string>& argv);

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
