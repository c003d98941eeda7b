#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <stdexcept>

extern char** environ;

namespace granshear::apps {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void record_signal(int sig) {
  g_signal = sig;
}
}  // namespace

std::filesystem::path self_executable() {
  std::error_code ec;
  std::string p = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw std::runtime_error("cannot locate the granshear executable: " + ec.message());
  // A rebuild while this process runs replaces the file: start the new one at the same path.
  const std::string deleted = " (deleted)";
  if (p.size() > deleted.size() &&
      p.compare(p.size() - deleted.size(), deleted.size(), deleted) == 0) {
    p.resize(p.size() - deleted.size());
  }
  return p;
}

namespace {
int exit_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}
}  // namespace

pid_t spawn_process(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty()) throw std::invalid_argument("spawn_process: no program");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> env;
  for (const auto& e : options.environment) env.push_back(const_cast<char*>(e.c_str()));
  env.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!options.log.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, options.log.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  if (options.own_process_group) {
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
  }
  // Output written before the child's must appear before it.
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  pid_t pid = -1;
  char** envp = options.environment.empty() ? environ : env.data();
  const int rc = options.search_path
                     ? posix_spawnp(&pid, args[0], &actions, &attr, args.data(), envp)
                     : posix_spawn(&pid, args[0], &actions, &attr, args.data(), envp);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  }
  return pid;
}

pid_t spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  SpawnOptions options;
  options.log = log;
  return spawn_process(argv, options);
}

int wait_process(pid_t pid) {
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, 0);
    if (w == pid) return exit_status(status);
    if (w < 0 && errno == EINTR) continue;
    throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
}

int run_forwarding_stop_signals(const std::vector<std::string>& argv) {
  ForwardingStopGuard guard;
  SpawnOptions options;
  options.own_process_group = true;
  const pid_t pid = spawn_process(argv, options);
  int forwarded = 0;
  int status = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &status, 0);
    if (w == pid) break;
    if (w < 0 && errno == EINTR) {
      const int sig = ForwardingStopGuard::signal_received();
      if (sig != 0 && forwarded == 0) {
        std::fprintf(stderr, "\n[granshear] signal %d: stopping %s and what it started ...\n", sig,
                     argv[0].c_str());
        killpg(pid, sig);
        forwarded = sig;
      }
      continue;
    }
    throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
  return forwarded ? 128 + forwarded : exit_status(status);
}

ChildExit wait_any_child() {
  int status = 0;
  for (;;) {
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid > 0) {
      return ChildExit{pid, exit_status(status)};
    }
    if (errno == EINTR && g_signal != 0) return {-1, 0};
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
}

ChildExit wait_any_child_for(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      return ChildExit{pid, exit_status(status)};
    }
    if (pid < 0 && errno != EINTR) {
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    if (g_signal != 0) return {-1, 0};
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return {0, 0};
    // Sleep in short slices; a stop signal interrupts nanosleep (no SA_RESTART).
    const auto left =
        std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(20));
    timespec ts{0, static_cast<long>(left.count())};
    nanosleep(&ts, nullptr);
  }
}

ForwardingStopGuard::ForwardingStopGuard() {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: waitpid returns EINTR
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

ForwardingStopGuard::~ForwardingStopGuard() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int ForwardingStopGuard::signal_received() {
  return g_signal;
}

}  // namespace granshear::apps
