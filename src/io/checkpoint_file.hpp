#pragma once
// Versioned, checksummed binary container for checkpoints.
//
// Layout (all integers little-endian):
//   header, 48 bytes
//     0  char[16] magic "GRANSHEAR-CKPT" padded with NUL
//    16  u32      container format version (kCheckpointFormatVersion)
//    20  u32      byte-order mark 0x01020304 (refuses files from a host of other endianness)
//    24  u64      payload size in bytes
//    32  u64      CRC-64/XZ of the payload
//    40  u64      CRC-64/XZ of header bytes 0..39
//   payload: a sequence of sections, each
//     u32 name length, name bytes (UTF-8, no NUL), u32 kind (1 value, 2 array, 3 string),
//     u64 element size, u64 element count, element size * count bytes of data
//
// Values are stored as the raw bytes of trivially copyable types: a checkpoint is read back by
// the same build family on the same kind of machine (x86-64 / aarch64 little-endian), which is
// what resuming a run needs. What the sections mean (and their own schema version) is up to the
// writer; the reader checks the element size of every section it is asked for, so a layout
// change of a struct is refused instead of misread.
//
// Every refusal is a CheckpointError whose message starts "checkpoint <file>: " followed by the
// problem, e.g. "checksum mismatch (file corrupted)", "truncated: expected 4096 bytes, found
// 100", "format version 3, this build reads 1", "missing section 'particles'", "section 'v' has
// element size 16, expected 24".
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/error.hpp"

namespace granshear::io {

inline constexpr std::uint32_t kCheckpointFormatVersion = 1;
inline constexpr std::size_t kCheckpointHeaderSize = 48;
inline constexpr char kCheckpointMagic[] = "GRANSHEAR-CKPT";

class CheckpointError : public Error {
 public:
  using Error::Error;
};

// CRC-64/XZ (ECMA-182 polynomial, reflected; check value of "123456789" 0x995DC9BBDF1939FA).
std::uint64_t crc64(std::string_view bytes, std::uint64_t crc = 0);

template <class T>
concept CheckpointPod =
    std::is_trivially_copyable_v<T> && !std::is_pointer_v<T> && !std::is_array_v<T>;

class CheckpointBuilder {
 public:
  // A single trivially copyable value (a counter, a double, a struct without pointers).
  template <CheckpointPod T>
  void put(std::string_view name, const T& value) {
    add(name, kValue, sizeof(T), 1, &value);
  }
  // An array of trivially copyable values.
  template <CheckpointPod T>
  void put(std::string_view name, std::span<const T> values) {
    add(name, kArray, sizeof(T), values.size(), values.data());
  }
  template <CheckpointPod T>
  void put(std::string_view name, const std::vector<T>& values) {
    put(name, std::span<const T>(values));
  }
  void put(std::string_view name, std::string_view text) {
    add(name, kString, 1, text.size(), text.data());
  }
  void put(std::string_view name, const std::string& text) { put(name, std::string_view(text)); }
  void put(std::string_view name, const char* text) { put(name, std::string_view(text)); }

  bool has(std::string_view name) const { return names_.count(std::string(name)) != 0; }

  // The complete file image (header + payload).
  std::string bytes() const;
  // Write the file image with write_file_atomic (temporary, fsync, rename, fsync directory).
  void write(const std::filesystem::path& path) const;

  enum Kind : std::uint32_t { kValue = 1, kArray = 2, kString = 3 };

 private:
  void add(std::string_view name, Kind kind, std::uint64_t element_size, std::uint64_t count,
           const void* data);

  std::string payload_;
  std::map<std::string, bool, std::less<>> names_;
};

// Writes a checkpoint section by section straight into the temporary of an AtomicFileWriter, so
// that no image of the file is held in memory (a checkpoint of 10^6 grains is ~136 MB): the same
// bytes as CheckpointBuilder::bytes() for the same sections. The header, which holds the payload's
// size and checksum, is written first as a placeholder and filled in by finish(). Crash safety is
// the AtomicFileWriter's: the target is replaced only by commit(); a writer destroyed before
// (an exception) removes the temporary and leaves the target untouched.
class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::filesystem::path target);

  template <CheckpointPod T>
  void put(std::string_view name, const T& value) {
    section(name, CheckpointBuilder::kValue, sizeof(T), 1);
    data(&value, sizeof(T));
  }
  template <CheckpointPod T>
  void put(std::string_view name, std::span<const T> values) {
    begin_array<T>(name, values.size());
    append(values);
  }
  template <CheckpointPod T>
  void put(std::string_view name, const std::vector<T>& values) {
    put(name, std::span<const T>(values));
  }
  void put(std::string_view name, std::string_view text) {
    section(name, CheckpointBuilder::kString, 1, text.size());
    data(text.data(), text.size());
  }
  void put(std::string_view name, const std::string& text) { put(name, std::string_view(text)); }
  void put(std::string_view name, const char* text) { put(name, std::string_view(text)); }

  // An array section of `count` elements given in pieces: begin_array, then append until all
  // `count` are given (a CheckpointError otherwise, at the next section or at finish()).
  template <CheckpointPod T>
  void begin_array(std::string_view name, std::uint64_t count) {
    section(name, CheckpointBuilder::kArray, sizeof(T), count);
    pending_ = count * sizeof(T);
  }
  template <CheckpointPod T>
  void append(std::span<const T> values) {
    append_bytes(values.data(), values.size_bytes());
  }

  bool has(std::string_view name) const { return names_.count(std::string(name)) != 0; }

  // The file is complete in the temporary (header filled in); the target is still untouched.
  void finish();
  // Replace the target (finish() first if not yet done): fsync, rename, fsync the directory.
  void commit();
  const std::filesystem::path& target() const { return file_.target(); }

 private:
  void section(std::string_view name, std::uint32_t kind, std::uint64_t element_size,
               std::uint64_t count);
  void data(const void* bytes, std::size_t size);
  void append_bytes(const void* bytes, std::size_t size);
  void check_complete() const;

  AtomicFileWriter file_;
  std::uint64_t payload_size_ = 0;
  std::uint64_t crc_ = 0;
  std::uint64_t pending_ = 0;  // bytes the current array section still needs
  std::string current_;        // its name (for messages)
  bool finished_ = false;
  std::map<std::string, bool, std::less<>> names_;
};

class CheckpointReader {
 public:
  // Verify a checkpoint file (its checksums, read through in pieces) and keep it open: sections
  // are read from the file when asked for, so the reader holds no image of the file (a
  // checkpoint of 10^6 grains is ~136 MB). Throws CheckpointError (also for I/O errors).
  explicit CheckpointReader(const std::filesystem::path& path);
  // Verify an in-memory file image; `source` names it in messages.
  static CheckpointReader from_bytes(std::string bytes, std::string source);

  std::uint32_t format_version() const { return version_; }
  const std::string& source() const { return source_; }
  bool has(std::string_view name) const { return sections_.find(name) != sections_.end(); }
  std::vector<std::string> names() const;

  template <CheckpointPod T>
  T get(std::string_view name) const {
    const Section& s = find(name, CheckpointBuilder::kValue, sizeof(T));
    T value;
    read_at(s.offset, sizeof(T), &value);
    return value;
  }
  template <CheckpointPod T>
  std::vector<T> get_vector(std::string_view name) const {
    const Section& s = find(name, CheckpointBuilder::kArray, sizeof(T));
    std::vector<T> out(s.count);
    if (s.count > 0) read_at(s.offset, s.count * sizeof(T), out.data());
    return out;
  }
  std::string get_string(std::string_view name) const;
  // The length of an array section (its element size checked as by get_vector).
  template <CheckpointPod T>
  std::uint64_t array_size(std::string_view name) const {
    return find(name, CheckpointBuilder::kArray, sizeof(T)).count;
  }
  // Elements [begin, begin + count) of an array section, read from the file alone (a large
  // array in pieces, without holding all of it).
  template <CheckpointPod T>
  std::vector<T> get_range(std::string_view name, std::uint64_t begin, std::uint64_t count) const {
    const Section& s = find(name, CheckpointBuilder::kArray, sizeof(T));
    if (begin > s.count || count > s.count - begin) {
      refuse("section '" + std::string(name) + "' has " + std::to_string(s.count) +
             " elements, rows " + std::to_string(begin) + " to " + std::to_string(begin + count) +
             " were asked for");
    }
    std::vector<T> out(count);
    if (count > 0) read_at(s.offset + begin * sizeof(T), count * sizeof(T), out.data());
    return out;
  }

 private:
  struct Section {
    std::uint32_t kind = 0;
    std::uint64_t element_size = 0;
    std::uint64_t count = 0;
    std::size_t offset = 0;  // into data_
  };
  CheckpointReader() = default;
  void parse();
  // Bytes [offset, offset + size) of the file (from memory or the open file).
  void read_at(std::uint64_t offset, std::size_t size, void* out) const;
  std::string bytes_at(std::uint64_t offset, std::size_t size) const;
  std::uint64_t crc_of(std::uint64_t offset, std::uint64_t size) const;

  struct File;  // the open file (shared by copies of the reader)
  [[noreturn]] void refuse(const std::string& problem) const;
  const Section& find(std::string_view name, std::uint32_t kind, std::uint64_t element_size) const;

  std::string source_;
  std::string data_;            // from_bytes: the image; from a file: empty
  std::shared_ptr<File> file_;  // from a file
  std::uint64_t size_ = 0;      // of the file image
  std::uint32_t version_ = 0;
  std::map<std::string, Section, std::less<>> sections_;
};

}  // namespace granshear::io
