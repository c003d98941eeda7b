// libFuzzer target: the checkpoint container reader, io::CheckpointReader::from_bytes, and the
// section accessors and the H5MD counts text a resume reads from it. Contract
// (src/io/checkpoint_file.hpp): a reader or an io::CheckpointError; never a crash, a hang, a
// sanitizer report, an out-of-bounds read or another exception.
//
// A random mutation almost never keeps both CRC-64s valid, so every input is tried twice: as
// it is (the header and checksum checks), and with its header repaired (magic, version, byte
// order, payload size and both checksums recomputed), which sends arbitrary bytes into the
// section-table parser and the typed accessors behind the checksum.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "io/checkpoint_file.hpp"
#include "io/h5md.hpp"

namespace {

using granshear::io::CheckpointReader;

void put_u64(std::string& s, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

void exercise(const CheckpointReader& r) {
  for (const std::string& name : r.names()) {
    try {
      (void)r.get_string(name);
    } catch (const granshear::io::Error&) {
    }
    try {
      (void)r.get_vector<double>(name);
    } catch (const granshear::io::Error&) {
    }
    try {
      (void)r.get_vector<std::array<std::int32_t, 3>>(name);
    } catch (const granshear::io::Error&) {
    }
    try {
      (void)r.get<std::uint64_t>(name);
    } catch (const granshear::io::Error&) {
    }
  }
  if (r.has("h5md_counts")) {
    try {
      (void)granshear::io::H5mdCounts::parse(r.get_string("h5md_counts"));
    } catch (const granshear::io::Error&) {
    }
  }
}

void try_parse(std::string bytes) {
  try {
    exercise(CheckpointReader::from_bytes(std::move(bytes), "fuzz.bin"));
  } catch (const granshear::io::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  try_parse(raw);

  // Repaired header + the input as payload (its first 48 bytes, if any, are overwritten by
  // the header; short inputs become an all-payload file).
  const std::size_t H = granshear::io::kCheckpointHeaderSize;
  std::string fixed(H, '\0');
  fixed += raw.size() > H ? raw.substr(H) : raw;
  std::memcpy(fixed.data(), granshear::io::kCheckpointMagic,
              sizeof(granshear::io::kCheckpointMagic) - 1);
  const std::uint32_t version = granshear::io::kCheckpointFormatVersion, bom = 0x01020304u;
  for (int i = 0; i < 4; ++i) fixed[16 + i] = static_cast<char>((version >> (8 * i)) & 0xff);
  std::memcpy(fixed.data() + 20, &bom, 4);
  const std::string_view payload(fixed.data() + H, fixed.size() - H);
  put_u64(fixed, 24, payload.size());
  put_u64(fixed, 32, granshear::io::crc64(payload));
  put_u64(fixed, 40, granshear::io::crc64(std::string_view(fixed.data(), 40)));
  try_parse(std::move(fixed));
  return 0;
}
