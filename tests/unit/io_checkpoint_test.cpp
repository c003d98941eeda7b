#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <span>

#include "core/vec.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::TempDir;

struct Counters {
  std::uint64_t collisions;
  std::uint64_t events;
  double time;
  double strain;
};

CheckpointBuilder sample_builder() {
  CheckpointBuilder b;
  b.put("schema", std::uint32_t{7});
  b.put("counters", Counters{123456789012ull, 42, 3.25, -0.125});
  b.put("r", std::vector<Vec3>{{1, 2, 3}, {-0.0, 1e-300, 1e300}, {0.1, 0.2, 0.3}});
  b.put("empty", std::vector<double>{});
  b.put("rng", std::vector<std::uint64_t>{1, 2, 3, 0xffffffffffffffffull});
  b.put("config", std::string("[system]\nN = 500\n"));
  b.put("note", "");
  return b;
}

void expect_refused(const std::string& bytes, const std::string& what) {
  try {
    CheckpointReader::from_bytes(bytes, "/x/checkpoint.bin");
    ADD_FAILURE() << "expected refusal containing '" << what << "'";
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("checkpoint /x/checkpoint.bin: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(IoCheckpoint, Crc64CheckValue) {
  EXPECT_EQ(crc64("123456789"), 0x995DC9BBDF1939FAull);
  EXPECT_EQ(crc64(""), 0u);
  // Incremental use gives the same result.
  EXPECT_EQ(crc64("6789", crc64("12345")), crc64("123456789"));
}

TEST(IoCheckpoint, RoundTripInMemoryAndOnDisk) {
  TempDir dir;
  const auto b = sample_builder();
  const auto p = dir / "checkpoint.bin";
  b.write(p);
  for (const auto& r : {CheckpointReader(p), CheckpointReader::from_bytes(b.bytes(), "memory")}) {
    EXPECT_EQ(r.format_version(), kCheckpointFormatVersion);
    EXPECT_EQ(r.get<std::uint32_t>("schema"), 7u);
    const auto c = r.get<Counters>("counters");
    EXPECT_EQ(c.collisions, 123456789012ull);
    EXPECT_EQ(c.events, 42u);
    EXPECT_EQ(c.time, 3.25);
    EXPECT_EQ(c.strain, -0.125);
    const auto pos = r.get_vector<Vec3>("r");
    ASSERT_EQ(pos.size(), 3u);
    EXPECT_EQ(pos[1].y, 1e-300);
    EXPECT_TRUE(std::signbit(pos[1].x));
    EXPECT_EQ(pos[2], (Vec3{0.1, 0.2, 0.3}));
    EXPECT_TRUE(r.get_vector<double>("empty").empty());
    EXPECT_EQ(r.get_vector<std::uint64_t>("rng").back(), 0xffffffffffffffffull);
    EXPECT_EQ(r.get_string("config"), "[system]\nN = 500\n");
    EXPECT_EQ(r.get_string("note"), "");
    EXPECT_TRUE(r.has("r"));
    EXPECT_FALSE(r.has("v"));
    EXPECT_EQ(r.names().size(), 7u);
  }
  // The same content gives the same bytes.
  EXPECT_EQ(sample_builder().bytes(), b.bytes());
}

TEST(IoCheckpoint, HeaderLayout) {
  const std::string bytes = sample_builder().bytes();
  ASSERT_GE(bytes.size(), kCheckpointHeaderSize);
  EXPECT_EQ(bytes.substr(0, 14), "GRANSHEAR-CKPT");
  std::uint32_t version;
  std::memcpy(&version, bytes.data() + 16, 4);
  EXPECT_EQ(version, kCheckpointFormatVersion);
  std::uint64_t size;
  std::memcpy(&size, bytes.data() + 24, 8);
  EXPECT_EQ(size + kCheckpointHeaderSize, bytes.size());
}

TEST(IoCheckpoint, RefusesTruncatedFiles) {
  const std::string bytes = sample_builder().bytes();
  expect_refused("", "empty file");
  expect_refused(bytes.substr(0, 30), "truncated: expected at least 48 bytes");
  for (std::size_t cut : {std::size_t{48}, std::size_t{60}, bytes.size() - 1}) {
    expect_refused(bytes.substr(0, cut), "truncated: expected " + std::to_string(bytes.size()) +
                                             " bytes, found " + std::to_string(cut));
  }
}

TEST(IoCheckpoint, RefusesCorruptedFiles) {
  const std::string good = sample_builder().bytes();
  // Flip one byte anywhere in the payload.
  for (std::size_t at = kCheckpointHeaderSize; at < good.size(); at += 7) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x20);
    expect_refused(bad, "checksum mismatch (file corrupted)");
  }
  // Flip a byte of the header's size or checksum fields.
  for (std::size_t at : {24u, 33u, 41u}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    expect_refused(bad, "header checksum mismatch (file corrupted)");
  }
  std::string bad_magic = good;
  bad_magic[0] = 'X';
  expect_refused(bad_magic, "not a granshear checkpoint");
  expect_refused("just some text file that is long enough to hold a header.......",
                 "not a granshear checkpoint");
  expect_refused(good + "extra", "trailing data");
}

TEST(IoCheckpoint, RefusesOtherFormatVersions) {
  std::string bytes = sample_builder().bytes();
  const std::uint32_t v3 = 3;
  std::memcpy(bytes.data() + 16, &v3, 4);
  expect_refused(bytes, "format version 3, this build reads 1");
}

TEST(IoCheckpoint, RefusesMissingOrMismatchedSections) {
  const auto r = CheckpointReader::from_bytes(sample_builder().bytes(), "/x/checkpoint.bin");
  auto refused = [&](auto&& f, const std::string& what) {
    try {
      f();
      ADD_FAILURE() << "expected refusal containing '" << what << "'";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused([&] { r.get_vector<Vec3>("particles"); }, "missing section 'particles'");
  struct Sixteen {
    double a, b;
  };
  refused([&] { r.get_vector<Sixteen>("r"); }, "section 'r' has element size 24, expected 16");
  refused([&] { r.get<std::uint64_t>("schema"); },
          "section 'schema' has element size 4, expected 8");
  refused([&] { r.get<Vec3>("r"); }, "section 'r' is an array, expected a single value");
  refused([&] { r.get_string("schema"); }, "section 'schema' is a single value, expected a string");
  refused([&] { r.get_vector<char>("config"); }, "is a string, expected an array");
}

TEST(IoCheckpoint, RefusesUnreadableFileNamingIt) {
  TempDir dir;
  const auto p = dir / "nope.bin";
  try {
    CheckpointReader r(p);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint " + p.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos);
  }
}

TEST(IoCheckpoint, DuplicateSectionIsAProgrammingError) {
  CheckpointBuilder b;
  b.put("x", 1.0);
  EXPECT_THROW(b.put("x", 2.0), CheckpointError);
  EXPECT_THROW(b.put("", 2.0), CheckpointError);
}

// The streaming writer: the same bytes as the builder, whatever the pieces, and the target is
// replaced only by commit().
TEST(IoCheckpoint, StreamingWriterWritesTheBuildersBytes) {
  TempDir dir;
  const auto p = dir / "checkpoint.bin";
  const std::vector<Vec3> r{{1, 2, 3}, {-0.0, 1e-300, 1e300}, {0.1, 0.2, 0.3}};
  {
    CheckpointWriter w(p);
    w.put("schema", std::uint32_t{7});
    w.put("counters", Counters{123456789012ull, 42, 3.25, -0.125});
    w.begin_array<Vec3>("r", r.size());  // in pieces of 2 and 1
    w.append(std::span<const Vec3>(r.data(), 2));
    w.append(std::span<const Vec3>(r.data() + 2, 1));
    w.put("empty", std::vector<double>{});
    w.put("rng", std::vector<std::uint64_t>{1, 2, 3, 0xffffffffffffffffull});
    w.put("config", std::string("[system]\nN = 500\n"));
    w.put("note", "");
    EXPECT_TRUE(w.has("rng"));
    EXPECT_FALSE(w.has("nothing"));
    w.finish();
    EXPECT_FALSE(std::filesystem::exists(p));  // not before commit()
    w.commit();
  }
  EXPECT_EQ(read_file(p), sample_builder().bytes());
  const CheckpointReader back(p);
  EXPECT_EQ(back.get_vector<Vec3>("r")[1].z, 1e300);
}

TEST(IoCheckpoint, StreamingWriterLargeSectionsMatchTheBuilder) {
  // Sections larger than the file writer's buffer (1 MiB) go straight to the file.
  TempDir dir;
  std::vector<double> big(300000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = 0.5 * static_cast<double>(i) - 7;
  CheckpointBuilder b;
  b.put("head", 1.5);
  b.put("big", big);
  b.put("tail", "end");
  CheckpointWriter w(dir / "c.bin");
  w.put("head", 1.5);
  w.begin_array<double>("big", big.size());
  for (std::size_t i = 0; i < big.size(); i += 70000) {
    w.append(std::span<const double>(big.data() + i, std::min<std::size_t>(70000, big.size() - i)));
  }
  w.put("tail", "end");
  w.commit();
  EXPECT_EQ(read_file(dir / "c.bin"), b.bytes());
}

TEST(IoCheckpoint, StreamingWriterRefusesWrongSizesAndKeepsTheTarget) {
  TempDir dir;
  const auto p = dir / "checkpoint.bin";
  write_file_atomic(p, "old");
  {
    CheckpointWriter w(p);
    w.begin_array<double>("v", 3);
    const double two[2] = {1, 2};
    w.append(std::span<const double>(two, 2));
    try {
      w.put("next", 1);
      ADD_FAILURE() << "a short section was accepted";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("section 'v' is 8 bytes short"), std::string::npos)
          << e.what();
    }
    EXPECT_THROW(w.append(std::span<const double>(two, 2)), CheckpointError);  // one too many
    EXPECT_THROW(w.finish(), CheckpointError);
    EXPECT_THROW(w.put("", 1), CheckpointError);
  }  // destroyed uncommitted: the temporary goes, the target stays
  EXPECT_EQ(read_file(p), "old");
  EXPECT_FALSE(std::filesystem::exists(temporary_path_for(p)));
  CheckpointWriter w(p);
  w.put("a", 1);
  EXPECT_THROW(w.put("a", 2), CheckpointError);
}

TEST(IoCheckpoint, FileReaderReadsSectionsFromTheOpenFile) {
  // The reader keeps the file open and reads sections when asked: a checkpoint renamed over it
  // afterwards (the next one) does not change what it reads.
  TempDir dir;
  const auto p = dir / "checkpoint.bin";
  std::vector<double> big(200000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<double>(i) / 3;
  CheckpointBuilder a;
  a.put("big", big);
  a.put("text", "first");
  a.write(p);
  const CheckpointReader r(p);
  CheckpointBuilder b;
  b.put("text", "second");
  b.write(p);
  EXPECT_EQ(r.get_vector<double>("big"), big);
  EXPECT_EQ(r.get_string("text"), "first");
  EXPECT_EQ(CheckpointReader(p).get_string("text"), "second");
  // A copy of the reader shares the open file.
  const CheckpointReader copy = r;
  EXPECT_EQ(copy.get_vector<double>("big")[199999], big[199999]);
}

}  // namespace
}  // namespace granshear::io
