// Fault test of the H5MD resume protocol: a writer process is killed with SIGKILL at random
// moments; each time the file is reopened, cut back to the counts of the last "checkpoint"
// and continued. The final file must have the same content as one written without
// interruption.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "io/atomic_file.hpp"
#include "io/h5md.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::TempDir;

constexpr std::size_t kN = 200;
constexpr int kSamples = 3000;

Snapshot frame(int k) {
  std::mt19937_64 rng(k);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Snapshot s;
  s.L = 9.0;
  s.shear_rate = 0.1;
  s.time = 0.1 * k;
  s.offset = std::fmod(s.shear_rate * s.L * s.time, s.L);
  s.collisions = 100u * k;
  for (std::size_t i = 0; i < kN; ++i) {
    s.r.push_back({u(rng) * s.L, u(rng) * s.L, u(rng) * s.L});
    s.v.push_back({u(rng), u(rng), u(rng)});
    s.image.push_back({0, 0, 0});
  }
  return s;
}

void sample(H5mdWriter& w, int k) {
  w.append_observable("T", 100u * k, 0.1 * k, 1.0 / (k + 1));
  const std::vector<double> m = {0.5 * k, -0.25 * k};
  w.append_observable("mode_ux", 100u * k, 0.1 * k, m);
  if (k % 5 == 0) w.append_frame(frame(k));
}

// The "run" from sample `from` on; every 7 samples a checkpoint: flush the file, then record
// the counts and the next sample index atomically (as the checkpoint file would).
void run(H5mdWriter& w, int from, const std::filesystem::path& ckpt) {
  for (int k = from; k < kSamples; ++k) {
    sample(w, k);
    if (k % 7 == 6) {
      w.flush();
      // Rename makes the record atomic against SIGKILL (no fsync needed: the page cache
      // survives the process).
      test::spit(ckpt.string() + ".tmp", std::to_string(k + 1) + "\n" + w.counts().serialize());
      std::filesystem::rename(ckpt.string() + ".tmp", ckpt);
    }
  }
}

H5mdMetadata meta() {
  H5mdMetadata m;
  m.config_toml = "[system]\nN = 200\n";
  m.seed = 5;
  return m;
}

TEST(IoH5mdKill, ResumeAfterSigkillGivesTheSameFile) {
  TempDir dir;
  const auto straight = dir / "straight.h5";
  {
    H5mdWriter w(straight, kN, meta());
    run(w, 0, dir / "unused.ckpt");
  }
  const auto path = dir / "trajectory.h5";
  const auto ckpt = dir / "state.ckpt";
  std::mt19937 rng(12345);
  int kills = 0, resumes = 0;
  for (int attempt = 0; attempt < 200 && kills < 30; ++attempt) {
    int next = 0;
    std::string counts;
    if (std::filesystem::exists(ckpt)) {
      const std::string text = read_file(ckpt);
      const auto nl = text.find('\n');
      next = std::stoi(text.substr(0, nl));
      counts = text.substr(nl + 1);
    }
    if (next >= kSamples) break;
    if (std::getenv("GRANSHEAR_TEST_VERBOSE"))
      std::printf("attempt %d: resume at sample %d\n", attempt, next);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        if (counts.empty()) {
          H5mdWriter w(path, kN, meta());
          run(w, 0, ckpt);
        } else {
          auto w = H5mdWriter::resume(path, kN, H5mdCounts::parse(counts));
          run(w, next, ckpt);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "child: %s\n", e.what());
        ::_exit(3);
      }
      ::_exit(0);
    }
    std::this_thread::sleep_for(
        std::chrono::microseconds(std::uniform_int_distribution<int>(0, 150000)(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) {
      ++kills;
    } else {
      ASSERT_TRUE(WIFEXITED(status));
      ASSERT_EQ(WEXITSTATUS(status), 0) << "the resumed writer failed (see stderr)";
    }
    if (!counts.empty()) ++resumes;
  }
  // Finish whatever is left without interruption.
  {
    const std::string text = read_file(ckpt);
    const auto nl = text.find('\n');
    const int next = std::stoi(text.substr(0, nl));
    auto w = H5mdWriter::resume(path, kN, H5mdCounts::parse(text.substr(nl + 1)));
    run(w, next, ckpt);
  }
  std::string out;
  const int rc =
      test::run(std::string(GRANSHEAR_PYTHON_EXECUTABLE) + " " + GRANSHEAR_SOURCE_DIR +
                    "/tests/unit/data/compare_h5.py " + straight.string() + " " + path.string(),
                &out);
  EXPECT_EQ(rc, 0) << out;
  std::printf("kills %d, resumes %d\n", kills, resumes);
  EXPECT_GT(kills, 5);
}

}  // namespace
}  // namespace granshear::io
