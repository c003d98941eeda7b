#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace granshear::io {
namespace {

constexpr std::size_t kBufferSize = 1 << 20;

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path, int err) {
  throw IoError("cannot " + what + " " + path.string() + ": " + std::strerror(err));
}

void write_all(int fd, std::string_view bytes, const std::filesystem::path& path) {
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", path, errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void fsync_fd(int fd, const std::filesystem::path& path) {
  while (::fsync(fd) != 0) {
    if (errno == EINTR) continue;
    // Some file systems (e.g. certain FUSE or /proc-like mounts) do not support fsync on
    // directories; that is not an error for the data we care about.
    if (errno == EINVAL || errno == ENOTSUP) return;
    fail("fsync", path, errno);
  }
}

std::filesystem::path parent_or_dot(const std::filesystem::path& p) {
  auto parent = p.parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

}  // namespace

std::filesystem::path temporary_path_for(const std::filesystem::path& target) {
  auto tmp = target;
  tmp += ".tmp";
  return tmp;
}

void fsync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("open directory", dir, errno);
  try {
    fsync_fd(fd, dir);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

void fsync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("open", path, errno);
  try {
    fsync_fd(fd, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

std::string read_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("open", path, errno);
  std::string out;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    fail("read", path, EISDIR);
  }
  if (st.st_size > 0) out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      fail("read", path, err);
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFileWriter w(path);
  w.write(bytes);
  w.commit();
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path target)
    : target_(std::move(target)), tmp_(temporary_path_for(target_)) {
  if (target_.empty()) throw IoError("cannot write a file with an empty path");
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int err = errno;
    throw IoError("cannot create " + tmp_.string() + " (temporary for " + target_.string() +
                  "): " + std::strerror(err));
  }
  buffer_.reserve(kBufferSize);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) abort();
}

void AtomicFileWriter::abort() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!committed_) {
    ::unlink(tmp_.c_str());
    committed_ = true;  // nothing left to clean up
  }
  buffer_.clear();
}

void AtomicFileWriter::flush_buffer() {
  if (buffer_.empty()) return;
  write_all(fd_, buffer_, tmp_);
  buffer_.clear();
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (fd_ < 0) throw IoError("cannot write " + target_.string() + ": writer already closed");
  written_ += bytes.size();
  try {
    if (buffer_.size() + bytes.size() > kBufferSize) {
      flush_buffer();
      if (bytes.size() >= kBufferSize) {
        write_all(fd_, bytes, tmp_);
        return;
      }
    }
    buffer_.append(bytes);
  } catch (...) {
    abort();
    throw;
  }
}

void AtomicFileWriter::overwrite(std::uint64_t offset, std::string_view bytes) {
  if (fd_ < 0) throw IoError("cannot write " + target_.string() + ": writer already closed");
  if (offset > written_ || bytes.size() > written_ - offset) {
    throw IoError("cannot overwrite bytes " + std::to_string(offset) + " to " +
                  std::to_string(offset + bytes.size()) + " of " + tmp_.string() + ": only " +
                  std::to_string(written_) + " bytes are written");
  }
  try {
    flush_buffer();
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    auto at = static_cast<off_t>(offset);
    while (left > 0) {
      const ssize_t n = ::pwrite(fd_, p, left, at);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("write", tmp_, errno);
      }
      p += n;
      at += n;
      left -= static_cast<std::size_t>(n);
    }
  } catch (...) {
    abort();
    throw;
  }
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw IoError("cannot commit " + target_.string() + ": writer already closed");
  try {
    flush_buffer();
    fsync_fd(fd_, tmp_);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("close", tmp_, errno);
    if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      throw IoError("cannot rename " + tmp_.string() + " to " + target_.string() + ": " +
                    std::strerror(err));
    }
    committed_ = true;
    fsync_directory(parent_or_dot(target_));
  } catch (...) {
    if (!committed_) abort();
    throw;
  }
}

}  // namespace granshear::io
