#include "simulation/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <utility>

#include "simulation/simulation.hpp"

namespace granshear::simulation {

namespace fs = std::filesystem;

namespace {

std::string read_all(int fd) {
  std::string s;
  char buf[4096];
  off_t off = 0;
  for (;;) {
    const ssize_t n = pread(fd, buf, sizeof buf, off);
    if (n <= 0) break;
    s.append(buf, static_cast<std::size_t>(n));
    off += n;
    if (s.size() > (1u << 20)) break;  // not a lock file of ours
  }
  return s;
}

std::optional<LockHolder> parse_holder(const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return std::nullopt;
  LockHolder h;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    h.host = j.value("host", "");
    h.pid = j.value("pid", 0L);
    h.started = j.value("started", "");
    h.command = j.value("command", "");
  } catch (const std::exception&) {
    h.host = "";  // unreadable (being written, or not ours): holder unknown
  }
  return h;
}

std::string holder_json(const std::string& command) {
  nlohmann::ordered_json j;
  j["host"] = host_name();
  j["pid"] = static_cast<long>(getpid());
  j["started"] = iso_utc(unix_time_now());
  j["command"] = command;
  return j.dump() + "\n";
}

// Replace the file's content in place (the lock belongs to the inode: no rename).
void write_content(int fd, const std::string& text, const fs::path& path) {
  if (ftruncate(fd, 0) != 0 ||
      pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    throw SetupError("cannot write the lock file " + path.string() + ": " + std::strerror(errno));
  }
}

bool process_alive(long pid) {
  if (pid <= 0) return false;
  return kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

std::string busy_message(const fs::path& dir, const fs::path& path,
                         const std::optional<LockHolder>& h) {
  std::string who = h && h->pid > 0 ? "another granshear run (" + h->describe() + ")"
                                    : "another process (its lock file names no holder yet)";
  return "run directory '" + dir.string() + "' is in use: " + who + " holds " + path.string() +
         "; a second writer would corrupt the run. Wait for that run to end, or stop it (on "
         "SIGTERM it writes a checkpoint; on a cluster find its job with squeue) and then "
         "continue with granshear run --resume " +
         dir.string();
}

}  // namespace

std::string LockHolder::describe() const {
  std::string s = "host " + (host.empty() ? std::string("?") : host) + ", PID " +
                  (pid > 0 ? std::to_string(pid) : std::string("?"));
  if (!started.empty()) s += ", started " + started;
  return s;
}

fs::path run_lock_path(const fs::path& dir) {
  return dir / "run.lock";
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == 0) return "unknown";
  return buf;
}

double unix_time_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::string iso_utc(double unix_seconds) {
  const std::time_t t = static_cast<std::time_t>(std::floor(unix_seconds));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

RunLock RunLock::acquire(const fs::path& dir, const std::string& command) {
  RunLock lock;
  lock.path_ = run_lock_path(dir);
  const std::string path = lock.path_.string();
  for (int attempt = 0;; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw SetupError("cannot create the lock file " + path + ": " + std::strerror(errno));
    }
    bool flock_works = true;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      if (err == EWOULDBLOCK) {
        const std::optional<LockHolder> h = parse_holder(read_all(fd));
        ::close(fd);
        throw SetupError(busy_message(dir, lock.path_, h));
      }
      if (err != ENOLCK && err != EOPNOTSUPP && err != ENOSYS && err != EINVAL) {
        ::close(fd);
        throw SetupError("cannot lock " + path + ": " + std::strerror(err));
      }
      flock_works = false;  // this file system has no flock: the content is the lock
    }
    // The file may have been replaced between open and flock: lock the one in the directory.
    struct stat a {
    }, b{};
    if (fstat(fd, &a) != 0 || ::stat(path.c_str(), &b) != 0 || a.st_ino != b.st_ino ||
        a.st_dev != b.st_dev) {
      ::close(fd);
      if (attempt < 10) continue;
      throw SetupError("cannot lock " + path + ": the file keeps being replaced");
    }
    const std::string text = read_all(fd);
    const std::optional<LockHolder> h = parse_holder(text);
    if (!flock_works && h) {
      const bool here = h->host == host_name();
      if (!here || (h->pid != getpid() && process_alive(h->pid))) {
        ::close(fd);
        throw SetupError(
            busy_message(dir, lock.path_, h) +
            (here ? std::string()
                  : " (this file system does not support flock, so whether that run still "
                    "writes cannot be checked from here: if it has ended, delete " +
                        path + ")"));
      }
    }
    lock.fd_ = fd;
    if (h) lock.previous_ = h;
    lock.previous_text_ = text;
    write_content(fd, holder_json(command), lock.path_);
    return lock;
  }
}

RunLock::RunLock(RunLock&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      path_(std::move(o.path_)),
      previous_(std::move(o.previous_)),
      previous_text_(std::move(o.previous_text_)) {}

RunLock& RunLock::operator=(RunLock&& o) noexcept {
  if (this != &o) {
    release();
    fd_ = std::exchange(o.fd_, -1);
    path_ = std::move(o.path_);
    previous_ = std::move(o.previous_);
    previous_text_ = std::move(o.previous_text_);
  }
  return *this;
}

RunLock::~RunLock() {
  release();
}

void RunLock::release() noexcept {
  if (fd_ < 0) return;
  if (ftruncate(fd_, 0) != 0) {
    // Nothing to do: the content is informational, the flock goes with the descriptor.
  }
  ::close(fd_);
  fd_ = -1;
}

void RunLock::give_back() noexcept {
  if (fd_ < 0) return;
  if (ftruncate(fd_, 0) != 0 || pwrite(fd_, previous_text_.data(), previous_text_.size(), 0) < 0) {
    // Best effort: the content is informational.
  }
  ::close(fd_);
  fd_ = -1;
}

}  // namespace granshear::simulation
