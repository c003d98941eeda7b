#pragma once
// One writer per run directory: an exclusive lock on DIR/run.lock, held by `granshear run` (and
// `--resume`) from before its first write until it exits (docs/output-formats.md, "run.lock").
//
// The lock is flock(2) on the file, which the kernel releases when the process ends however it
// ends (SIGKILL, out-of-memory killer): a lock left by a dead process is free and is simply taken.
// The file's content (host, PID, start time, command of the holder, as JSON) is informational:
// it names the holder in the refusal message and tells a later run whom it took over from. On a
// file system without flock (some NFS set-ups without a lock daemon) the content is the lock:
// a holder on this host is checked with kill(pid, 0); a holder on another host is refused,
// since it cannot be checked from here.
#include <filesystem>
#include <optional>
#include <string>

namespace granshear::simulation {

// What a lock file says about its holder.
struct LockHolder {
  std::string host;
  long pid = 0;
  std::string started;  // ISO 8601 UTC
  std::string command;
  // "host H, PID P, started S" (the parts that are known).
  std::string describe() const;
};

class RunLock {
 public:
  RunLock() = default;
  // Take the lock of run directory `dir` (which must exist), creating DIR/run.lock if needed,
  // and record this process in it. Throws SetupError naming the holder if another process holds
  // it, or the problem if the lock file cannot be created or locked.
  static RunLock acquire(const std::filesystem::path& dir, const std::string& command);

  RunLock(RunLock&& o) noexcept;
  RunLock& operator=(RunLock&& o) noexcept;
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  ~RunLock();  // release()

  // Empty the file and release the lock (the file stays: removing it would let a process that
  // opened it just before lock a file no longer in the directory).
  void release() noexcept;
  // Release it with the content it had when it was taken (a holder that is refused after all,
  // e.g. a run on another host that still looks alive, stays named in the file).
  void give_back() noexcept;
  bool held() const { return fd_ >= 0; }

  // The holder recorded in the file when it was taken, if any: a process that ended without
  // releasing it (killed), whose lock the kernel had already freed.
  const std::optional<LockHolder>& previous() const { return previous_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  int fd_ = -1;
  std::filesystem::path path_;
  std::optional<LockHolder> previous_;
  std::string previous_text_;
};

// The lock file of a run directory.
std::filesystem::path run_lock_path(const std::filesystem::path& dir);

// This host's name (gethostname), "unknown" if it has none.
std::string host_name();
// Seconds since the Unix epoch, and the same as ISO 8601 UTC ("2026-01-31T12:00:00Z").
double unix_time_now();
std::string iso_utc(double unix_seconds);

}  // namespace granshear::simulation
