#include <gtest/gtest.h>
#include <sys/stat.h>

#include "io/atomic_file.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::slurp;
using test::TempDir;

TEST(IoAtomicFile, WritesAndReplaces) {
  TempDir dir;
  const auto p = dir / "a.txt";
  write_file_atomic(p, "first");
  EXPECT_EQ(slurp(p), "first");
  write_file_atomic(p, std::string(3 << 20, 'x'));  // larger than the write buffer
  EXPECT_EQ(slurp(p), std::string(3 << 20, 'x'));
  write_file_atomic(p, "");
  EXPECT_EQ(slurp(p), "");
  EXPECT_FALSE(std::filesystem::exists(temporary_path_for(p)));
  EXPECT_EQ(read_file(p), "");
}

TEST(IoAtomicFile, StreamingWriterCommits) {
  TempDir dir;
  const auto p = dir / "s.txt";
  {
    AtomicFileWriter w(p);
    for (int i = 0; i < 1000; ++i) w.write(std::to_string(i) + "\n");
    EXPECT_TRUE(std::filesystem::exists(w.temporary()));
    EXPECT_FALSE(std::filesystem::exists(p));
    w.commit();
  }
  std::string expected;
  for (int i = 0; i < 1000; ++i) expected += std::to_string(i) + "\n";
  EXPECT_EQ(slurp(p), expected);
}

TEST(IoAtomicFile, UncommittedWriterLeavesTargetUntouched) {
  TempDir dir;
  const auto p = dir / "keep.txt";
  write_file_atomic(p, "old content");
  {
    AtomicFileWriter w(p);
    w.write("half of the new con");
    // destroyed without commit: as if the process had failed mid-write
  }
  EXPECT_EQ(slurp(p), "old content");
  EXPECT_FALSE(std::filesystem::exists(temporary_path_for(p)));
}

TEST(IoAtomicFile, OverwriteReplacesWrittenBytesOnly) {
  TempDir dir;
  const auto p = dir / "h.bin";
  {
    AtomicFileWriter w(p);
    w.write("HHHH");
    w.write(std::string(2 << 20, 'b'));  // past the buffer: part of it is on disk already
    w.write("tail");
    EXPECT_EQ(w.size(), 8u + (2u << 20));
    w.overwrite(0, "head");
    w.overwrite(w.size() - 2, "IL");
    try {
      w.overwrite(w.size() - 1, "xy");
      ADD_FAILURE() << "overwrote past the end";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("only " + std::to_string(w.size()) + " bytes"),
                std::string::npos)
          << e.what();
    }
  }  // destroyed uncommitted: the target was never created
  EXPECT_FALSE(std::filesystem::exists(p));
  AtomicFileWriter w(p);
  w.write("HHHH");
  w.write(std::string(2 << 20, 'b'));
  w.write("tail");
  w.overwrite(0, "head");
  w.overwrite(w.size() - 2, "IL");
  w.commit();
  EXPECT_EQ(slurp(p), "head" + std::string(2 << 20, 'b') + "taIL");
}

TEST(IoAtomicFile, StaleTemporaryIsOverwritten) {
  TempDir dir;
  const auto p = dir / "f.bin";
  test::spit(temporary_path_for(p), "garbage left by a killed process");
  write_file_atomic(p, "good");
  EXPECT_EQ(slurp(p), "good");
  EXPECT_FALSE(std::filesystem::exists(temporary_path_for(p)));
}

TEST(IoAtomicFile, ErrorsNameThePathAndReason) {
  TempDir dir;
  const auto p = dir / "no-such-dir" / "x.txt";
  try {
    write_file_atomic(p, "x");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  }
  try {
    read_file(dir / "missing.txt");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.txt: No such file or directory"),
              std::string::npos)
        << e.what();
  }
}

TEST(IoAtomicFile, UnwritableDirectoryIsRefused) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can write anywhere";
  TempDir dir;
  const auto ro = dir / "ro";
  std::filesystem::create_directory(ro);
  ::chmod(ro.c_str(), 0555);
  EXPECT_THROW(write_file_atomic(ro / "x", "x"), IoError);
  ::chmod(ro.c_str(), 0755);
}

}  // namespace
}  // namespace granshear::io
