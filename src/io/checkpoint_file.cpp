#include "io/checkpoint_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <limits>

#include "io/atomic_file.hpp"

namespace granshear::io {
namespace {

constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::uint64_t kCrc64Poly = 0xC96C5795D7870F42ull;  // ECMA-182, reflected

using Crc64Table = std::array<std::array<std::uint64_t, 256>, 8>;

constexpr Crc64Table make_crc64_table() {
  Crc64Table t{};
  for (std::uint64_t i = 0; i < 256; ++i) {
    std::uint64_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ kCrc64Poly : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t i = 0; i < 256; ++i) {
    for (std::size_t s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xff];
  }
  return t;
}

constexpr Crc64Table kCrc64Table = make_crc64_table();

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint32_t get_u32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}
std::uint64_t get_u64(const char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

const char* kind_name(std::uint32_t kind) {
  switch (kind) {
    case CheckpointBuilder::kValue:
      return "a single value";
    case CheckpointBuilder::kArray:
      return "an array";
    case CheckpointBuilder::kString:
      return "a string";
    default:
      return "of unknown kind";
  }
}

bool host_is_little_endian() {
  const std::uint32_t probe = kByteOrderMark;
  unsigned char first;
  std::memcpy(&first, &probe, 1);
  return first == 0x04;
}

// The 48-byte header for a payload of `size` bytes with checksum `crc`.
std::string file_header(std::uint64_t size, std::uint64_t crc) {
  std::string out;
  char magic[16] = {};
  std::memcpy(magic, kCheckpointMagic, sizeof(kCheckpointMagic) - 1);
  out.append(magic, 16);
  put_u32(out, kCheckpointFormatVersion);
  // The mark is written in host order: a reader on a host of the other byte order sees it
  // reversed and refuses the file (section data are raw host-order bytes).
  char mark[4];
  const std::uint32_t bom = kByteOrderMark;
  std::memcpy(mark, &bom, 4);
  out.append(mark, 4);
  put_u64(out, size);
  put_u64(out, crc);
  put_u64(out, crc64(std::string_view(out.data(), 40)));
  return out;
}

void check_section_name(std::string_view name) {
  if (name.empty()) throw CheckpointError("checkpoint: a section name must not be empty");
  if (name.size() > 4096) throw CheckpointError("checkpoint: section name too long");
}

// A section's table entry: name length, name, kind, element size, count.
void append_section_header(std::string& out, std::string_view name, std::uint32_t kind,
                           std::uint64_t element_size, std::uint64_t count) {
  put_u32(out, static_cast<std::uint32_t>(name.size()));
  out.append(name);
  put_u32(out, kind);
  put_u64(out, element_size);
  put_u64(out, count);
}

}  // namespace

std::uint64_t crc64(std::string_view bytes, std::uint64_t crc) {
  crc = ~crc;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t n = bytes.size();
  const auto& t = kCrc64Table;
  while (n >= 8) {
    std::uint64_t w = 0;
    for (int i = 0; i < 8; ++i) w |= std::uint64_t(p[i]) << (8 * i);
    crc ^= w;
    crc = t[7][crc & 0xff] ^ t[6][(crc >> 8) & 0xff] ^ t[5][(crc >> 16) & 0xff] ^
          t[4][(crc >> 24) & 0xff] ^ t[3][(crc >> 32) & 0xff] ^ t[2][(crc >> 40) & 0xff] ^
          t[1][(crc >> 48) & 0xff] ^ t[0][crc >> 56];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) crc = t[0][(crc ^ *p++) & 0xff] ^ (crc >> 8);
  return ~crc;
}

// ---------------------------------------------------------------------------------------------
// Builder

void CheckpointBuilder::add(std::string_view name, Kind kind, std::uint64_t element_size,
                            std::uint64_t count, const void* data) {
  check_section_name(name);
  if (!names_.emplace(std::string(name), true).second) {
    throw CheckpointError("checkpoint: duplicate section '" + std::string(name) + "'");
  }
  append_section_header(payload_, name, kind, element_size, count);
  if (count > 0) payload_.append(static_cast<const char*>(data), element_size * count);
}

std::string CheckpointBuilder::bytes() const {
  std::string out = file_header(payload_.size(), crc64(payload_));
  out.reserve(kCheckpointHeaderSize + payload_.size());
  out.append(payload_);
  return out;
}

void CheckpointBuilder::write(const std::filesystem::path& path) const {
  write_file_atomic(path, bytes());
}

// ---------------------------------------------------------------------------------------------
// Streaming writer

CheckpointWriter::CheckpointWriter(std::filesystem::path target) : file_(std::move(target)) {
  file_.write(std::string(kCheckpointHeaderSize, '\0'));  // filled in by finish()
}

void CheckpointWriter::check_complete() const {
  if (pending_ != 0) {
    throw CheckpointError("checkpoint " + file_.target().string() + ": section '" + current_ +
                          "' is " + std::to_string(pending_) + " bytes short of its size");
  }
}

void CheckpointWriter::section(std::string_view name, std::uint32_t kind,
                               std::uint64_t element_size, std::uint64_t count) {
  if (finished_) throw CheckpointError("checkpoint: section added after finish()");
  check_complete();
  check_section_name(name);
  if (!names_.emplace(std::string(name), true).second) {
    throw CheckpointError("checkpoint: duplicate section '" + std::string(name) + "'");
  }
  std::string h;
  append_section_header(h, name, kind, element_size, count);
  data(h.data(), h.size());
  current_ = std::string(name);
}

void CheckpointWriter::data(const void* bytes, std::size_t size) {
  if (size == 0) return;
  const std::string_view v(static_cast<const char*>(bytes), size);
  crc_ = crc64(v, crc_);
  payload_size_ += size;
  file_.write(v);
}

void CheckpointWriter::append_bytes(const void* bytes, std::size_t size) {
  if (size > pending_) {
    throw CheckpointError("checkpoint " + file_.target().string() + ": section '" + current_ +
                          "' given " + std::to_string(size - pending_) +
                          " bytes more than its size");
  }
  pending_ -= size;
  data(bytes, size);
}

void CheckpointWriter::finish() {
  if (finished_) return;
  check_complete();
  file_.overwrite(0, file_header(payload_size_, crc_));
  finished_ = true;
}

void CheckpointWriter::commit() {
  finish();
  file_.commit();
}

// ---------------------------------------------------------------------------------------------
// Reader

struct CheckpointReader::File {
  int fd = -1;
  explicit File(int f) : fd(f) {}
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File() {
    if (fd >= 0) ::close(fd);
  }
};

CheckpointReader::CheckpointReader(const std::filesystem::path& path) : source_(path.string()) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    refuse(std::string("cannot open ") + source_ + ": " + std::strerror(err));
  }
  file_ = std::make_shared<File>(fd);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    refuse(std::string("cannot read ") + source_ + ": " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode))
    refuse(std::string("cannot read ") + source_ + ": " + std::strerror(EISDIR));
  size_ = static_cast<std::uint64_t>(st.st_size);
  parse();
}

CheckpointReader CheckpointReader::from_bytes(std::string bytes, std::string source) {
  CheckpointReader r;
  r.source_ = std::move(source);
  r.data_ = std::move(bytes);
  r.size_ = r.data_.size();
  r.parse();
  return r;
}

void CheckpointReader::refuse(const std::string& problem) const {
  throw CheckpointError("checkpoint " + source_ + ": " + problem);
}

void CheckpointReader::read_at(std::uint64_t offset, std::size_t size, void* out) const {
  if (size == 0) return;
  if (!file_) {
    std::memcpy(out, data_.data() + offset, size);
    return;
  }
  auto* p = static_cast<char*>(out);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(file_->fd, p + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      refuse(std::string("cannot read ") + source_ + ": " + std::strerror(err));
    }
    if (n == 0) refuse("truncated while being read (the file changed)");
    done += static_cast<std::size_t>(n);
  }
}

std::string CheckpointReader::bytes_at(std::uint64_t offset, std::size_t size) const {
  std::string out(size, '\0');
  read_at(offset, size, out.data());
  return out;
}

std::uint64_t CheckpointReader::crc_of(std::uint64_t offset, std::uint64_t size) const {
  if (!file_) return crc64(std::string_view(data_.data() + offset, size));
  constexpr std::size_t kPiece = 1 << 20;
  std::string buf(static_cast<std::size_t>(std::min<std::uint64_t>(size, kPiece)), '\0');
  std::uint64_t crc = 0;
  while (size > 0) {
    const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(size, kPiece));
    read_at(offset, n, buf.data());
    crc = crc64(std::string_view(buf.data(), n), crc);
    offset += n;
    size -= n;
  }
  return crc;
}

void CheckpointReader::parse() {
  const std::uint64_t size = size_;
  if (size == 0) refuse("empty file (truncated: expected at least the 48-byte header)");
  const std::size_t magic_len = sizeof(kCheckpointMagic) - 1;
  const std::string head =
      bytes_at(0, static_cast<std::size_t>(std::min<std::uint64_t>(size, kCheckpointHeaderSize)));
  if (size < magic_len || std::memcmp(head.data(), kCheckpointMagic, magic_len) != 0) {
    refuse("not a granshear checkpoint (bad magic: the file does not start with \"" +
           std::string(kCheckpointMagic) + "\")");
  }
  if (size < kCheckpointHeaderSize) {
    refuse("truncated: expected at least " + std::to_string(kCheckpointHeaderSize) +
           " bytes (the header), found " + std::to_string(size));
  }
  const char* h = head.data();
  version_ = get_u32(h + 16);
  if (version_ != kCheckpointFormatVersion) {
    refuse("format version " + std::to_string(version_) + ", this build reads " +
           std::to_string(kCheckpointFormatVersion) +
           " (written by a different granshear version; resume with that version)");
  }
  std::uint32_t mark;
  std::memcpy(&mark, h + 20, 4);
  if (get_u64(h + 40) != crc64(std::string_view(h, 40))) {
    refuse("header checksum mismatch (file corrupted)");
  }
  if (mark != kByteOrderMark) {
    refuse(std::string("written on a machine of the other byte order (this host is ") +
           (host_is_little_endian() ? "little" : "big") + "-endian)");
  }
  const std::uint64_t payload_size = get_u64(h + 24);
  const std::uint64_t payload_crc = get_u64(h + 32);
  if (payload_size > std::numeric_limits<std::uint64_t>::max() - kCheckpointHeaderSize) {
    refuse("header corrupted (impossible payload size)");
  }
  const std::uint64_t expected = kCheckpointHeaderSize + payload_size;
  if (size < expected) {
    refuse("truncated: expected " + std::to_string(expected) + " bytes, found " +
           std::to_string(size));
  }
  if (size > expected) {
    refuse("has " + std::to_string(size) + " bytes, expected " + std::to_string(expected) +
           " (trailing data: file corrupted)");
  }
  if (crc_of(kCheckpointHeaderSize, payload_size) != payload_crc) {
    refuse("checksum mismatch (file corrupted)");
  }

  // Section table. The checksum matched, so a malformed table means a writer bug, but it is
  // still checked so that no read goes out of bounds.
  std::uint64_t pos = kCheckpointHeaderSize;
  auto need = [&](std::uint64_t n, const char* what) {
    if (n > size - pos) {
      refuse("malformed section table at byte " + std::to_string(pos) + ": " + what +
             " runs past the end of the file");
    }
  };
  while (pos < size) {
    need(4, "a section name length");
    const std::uint32_t name_len = get_u32(bytes_at(pos, 4).data());
    pos += 4;
    need(name_len, "a section name");
    std::string name = bytes_at(pos, name_len);
    pos += name_len;
    need(20, "a section header");
    const std::string sh = bytes_at(pos, 20);
    Section s;
    s.kind = get_u32(sh.data());
    s.element_size = get_u64(sh.data() + 4);
    s.count = get_u64(sh.data() + 12);
    pos += 20;
    if (s.kind < CheckpointBuilder::kValue || s.kind > CheckpointBuilder::kString) {
      refuse("section '" + name + "' has unknown kind " + std::to_string(s.kind));
    }
    if (s.element_size != 0 &&
        s.count > std::numeric_limits<std::uint64_t>::max() / s.element_size) {
      refuse("section '" + name + "' has an impossible size");
    }
    const std::uint64_t nbytes = s.element_size * s.count;
    need(nbytes, ("the data of section '" + name + "'").c_str());
    s.offset = pos;
    pos += nbytes;
    if (!sections_.emplace(name, s).second) refuse("duplicate section '" + name + "'");
  }
}

std::vector<std::string> CheckpointReader::names() const {
  std::vector<std::string> out;
  out.reserve(sections_.size());
  for (const auto& [name, s] : sections_) out.push_back(name);
  return out;
}

const CheckpointReader::Section& CheckpointReader::find(std::string_view name, std::uint32_t kind,
                                                        std::uint64_t element_size) const {
  const auto it = sections_.find(name);
  if (it == sections_.end()) refuse("missing section '" + std::string(name) + "'");
  const Section& s = it->second;
  if (s.kind != kind) {
    refuse("section '" + std::string(name) + "' is " + kind_name(s.kind) + ", expected " +
           kind_name(kind));
  }
  if (s.element_size != element_size) {
    refuse("section '" + std::string(name) + "' has element size " +
           std::to_string(s.element_size) + ", expected " + std::to_string(element_size));
  }
  if (kind == CheckpointBuilder::kValue && s.count != 1) {
    refuse("section '" + std::string(name) + "' holds " + std::to_string(s.count) +
           " values, expected 1");
  }
  return s;
}

std::string CheckpointReader::get_string(std::string_view name) const {
  const Section& s = find(name, CheckpointBuilder::kString, 1);
  return bytes_at(s.offset, s.count);
}

}  // namespace granshear::io
