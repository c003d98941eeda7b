#pragma once
// SIGINT / SIGTERM handling for long runs: the handler only records the signal; the event loop
// polls the flag, finishes the current event and returns, and the driver writes its checkpoint
// and outputs before exiting with 128 + signal.
#include <csignal>

namespace granshear::simulation {

// Non-zero once a stop was requested (holds the signal number).
volatile std::sig_atomic_t& stop_flag();

// Install the handlers (idempotent). The previous handlers are restored by the guard.
class StopSignalGuard {
 public:
  StopSignalGuard();
  ~StopSignalGuard();
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace granshear::simulation
