#pragma once
// Crash-safe file replacement: write to a temporary next to the target, fsync it, rename it over
// the target, fsync the directory. A reader (or a run resumed after SIGKILL or power loss) sees
// either the complete old file or the complete new one, never a mixture or a truncated file.
//
// The temporary is "<target>.tmp" in the same directory (rename is atomic only within one file
// system). A temporary left behind by a killed process is simply overwritten by the next write.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "io/error.hpp"

namespace granshear::io {

// Replace `path` atomically by `bytes`. Throws IoError naming the path and strerror.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// Read a whole file. Throws IoError naming the path and strerror.
std::string read_file(const std::filesystem::path& path);

// fsync a directory (makes a rename or a newly created file in it durable).
void fsync_directory(const std::filesystem::path& dir);

// fsync an existing file by path.
void fsync_file(const std::filesystem::path& path);

// The temporary name used for `target`.
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

// Streaming variant for large files (snapshots of many particles): buffered writes to the
// temporary, then commit(). Destroying an uncommitted writer removes the temporary and leaves
// the target untouched.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view bytes);
  // Replace bytes already written, at `offset` (a header whose checksum is known only once the
  // rest is written); the written size stays. Throws IoError if the range was not written yet.
  void overwrite(std::uint64_t offset, std::string_view bytes);
  // Bytes written so far (buffered or not).
  std::uint64_t size() const { return written_; }
  // Flush, fsync, close, rename over the target, fsync the directory.
  void commit();
  // Give up: close and remove the temporary (also done by the destructor).
  void abort() noexcept;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return tmp_; }

 private:
  void flush_buffer();

  std::filesystem::path target_;
  std::filesystem::path tmp_;
  int fd_ = -1;
  std::string buffer_;
  std::uint64_t written_ = 0;
  bool committed_ = false;
};

}  // namespace granshear::io
