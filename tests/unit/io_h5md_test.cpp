#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>

#include "io/h5md.hpp"
#include "io/json.hpp"
#include "io/number_format.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::TempDir;

const std::string kData = std::string(GRANSHEAR_SOURCE_DIR) + "/tests/unit/data/";
const std::string kPython = GRANSHEAR_PYTHON_EXECUTABLE;

Snapshot frame(std::size_t n, int k) {
  std::mt19937_64 rng(1000 + k);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Snapshot s;
  s.L = 5.0;
  s.shear_rate = 0.2;
  s.time = 0.5 * k;
  s.offset = std::fmod(s.shear_rate * s.L * s.time, s.L);
  s.collisions = 1000u * k;
  for (std::size_t i = 0; i < n; ++i) {
    s.r.push_back({u(rng) * s.L, u(rng) * s.L, u(rng) * s.L});
    s.v.push_back({u(rng), u(rng), u(rng)});
    s.image.push_back({k, -k, static_cast<std::int32_t>(i)});
  }
  return s;
}

H5mdMetadata metadata() {
  H5mdMetadata m;
  m.author = "Test Author";
  m.config_toml = "[system]\nN = 10\ndensity = 0.25\n";
  m.seed = 42;
  m.parameters = {{"stage_names", "equilibrate,production"}};
  return m;
}

// Writes samples of the observables for sample index k.
void observe(H5mdWriter& w, int k) {
  const std::uint64_t step = 500u * k;
  const double t = 0.25 * k;
  w.append_observable("T", step, t, 1.0 + 0.01 * k);
  const std::vector<double> p = {1.0 * k, 2.0 * k, 3.0 * k, 0.5, 0.25, -0.125};
  w.append_observable("pressure_tensor", step, t, p);
}

// Per-frame stage and alpha: frame k is in stage k / 2 with alpha 1 - 0.1 (k / 2).
H5mdFrameInfo info(int k) {
  return {k / 2, 1.0 - 0.1 * (k / 2)};
}

// The whole "run": frames every 2 samples.
void run(H5mdWriter& w, std::size_t n, int from, int to) {
  for (int k = from; k < to; ++k) {
    observe(w, k);
    if (k % 2 == 0) w.append_frame(frame(n, k / 2), info(k / 2));
  }
}

nlohmann::json expected(std::size_t n, int samples) {
  nlohmann::json e;
  const auto m = metadata();
  e["N"] = n;
  e["radius"] = m.radius;
  e["author"] = m.author;
  e["config"] = m.config_toml;
  e["seed"] = m.seed;
  e["parameters"] = {{"stage_names", "equilibrate,production"}};
  e["frames"] = nlohmann::json::array();
  nlohmann::json T = {{"step", nlohmann::json::array()},
                      {"time", nlohmann::json::array()},
                      {"value", nlohmann::json::array()}};
  nlohmann::json P = T;
  for (int k = 0; k < samples; ++k) {
    T["step"].push_back(500 * k);
    T["time"].push_back(0.25 * k);
    T["value"].push_back(1.0 + 0.01 * k);
    P["step"].push_back(500 * k);
    P["time"].push_back(0.25 * k);
    P["value"].push_back({1.0 * k, 2.0 * k, 3.0 * k, 0.5, 0.25, -0.125});
    if (k % 2 == 0) {
      const auto s = frame(n, k / 2);
      nlohmann::json f;
      f["step"] = s.collisions;
      f["time"] = s.time;
      f["L"] = s.L;
      f["offset"] = s.offset;
      f["shear_rate"] = s.shear_rate;
      f["stage"] = info(k / 2).stage;
      f["alpha"] = info(k / 2).alpha;
      for (std::size_t i = 0; i < n; ++i) {
        f["r"].push_back({s.r[i].x, s.r[i].y, s.r[i].z});
        f["v"].push_back({s.v[i].x, s.v[i].y, s.v[i].z});
        f["image"].push_back({s.image[i][0], s.image[i][1], s.image[i][2]});
      }
      e["frames"].push_back(f);
    }
  }
  e["observables"] = {{"T", T}, {"pressure_tensor", P}};
  return e;
}

void check_with_h5py(const std::filesystem::path& h5, const nlohmann::json& exp,
                     const TempDir& dir) {
  const auto json_path = dir / "expected.json";
  write_json_atomic(json_path, exp);
  std::string out;
  const int rc = test::run(
      kPython + " " + kData + "check_h5md.py " + h5.string() + " " + json_path.string(), &out);
  EXPECT_EQ(rc, 0) << out;
}

bool same_content(const std::filesystem::path& a, const std::filesystem::path& b,
                  std::string* out) {
  return test::run(kPython + " " + kData + "compare_h5.py " + a.string() + " " + b.string(), out) ==
         0;
}

TEST(IoH5md, WrittenFileReadsBackWithH5py) {
  TempDir dir;
  const auto p = dir / "trajectory.h5";
  constexpr std::size_t n = 10;
  {
    H5mdWriter w(p, n, metadata());
    run(w, n, 0, 7);
    EXPECT_EQ(w.frames(), 4u);
    EXPECT_EQ(w.samples("T"), 7u);
    EXPECT_EQ(w.samples("nope"), 0u);
    w.close();  // H5F_CLOSE_SEMI: throws if any HDF5 object was left open (a handle leak)
  }
  check_with_h5py(p, expected(n, 7), dir);
}

TEST(IoH5md, SnapshotWithoutImagesWritesZeros) {
  TempDir dir;
  const auto p = dir / "t.h5";
  auto s = frame(3, 1);
  s.image.clear();
  {
    H5mdWriter w(p, 3, metadata());
    w.append_frame(s);
  }
  std::string out;
  EXPECT_EQ(test::run(kPython +
                          " -c \"import h5py,sys; f=h5py.File(sys.argv[1]); "
                          "v=f['particles/all/image/value']; "
                          "assert v.shape==(1,3,3) and (v[()]==0).all()\" " +
                          p.string(),
                      &out),
            0)
      << out;
}

TEST(IoH5md, ResumedFileHasTheSameContentAsAnUninterruptedOne) {
  TempDir dir;
  constexpr std::size_t n = 6;
  const auto straight = dir / "straight.h5";
  const auto resumed = dir / "resumed.h5";
  {
    H5mdWriter w(straight, n, metadata());
    run(w, n, 0, 12);
  }
  std::string saved;
  {
    H5mdWriter w(resumed, n, metadata());
    run(w, n, 0, 5);
    w.sync();
    saved = w.counts().serialize();  // the checkpoint after sample 4
    run(w, n, 5, 8);                 // written after the checkpoint, then the run dies
    w.append_observable("late_observable", 9999, 1.0, 3.0);  // did not exist at the checkpoint
    w.flush();
  }
  {
    auto w = H5mdWriter::open_existing(resumed, n);
    EXPECT_EQ(w.frames(), 4u);
    EXPECT_EQ(w.samples("T"), 8u);
    const auto counts = H5mdCounts::parse(saved);
    EXPECT_EQ(counts.frames, 3u);
    EXPECT_EQ(counts.observables.at("T"), 5u);
    w.truncate(counts);
    EXPECT_EQ(w.counts(), counts);
    run(w, n, 5, 12);
  }
  std::string out;
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;
  check_with_h5py(resumed, expected(n, 12), dir);
}

TEST(IoH5md, ResumeRebuildsTheFileFromTheCheckpointCounts) {
  TempDir dir;
  constexpr std::size_t n = 6;
  const auto straight = dir / "straight.h5";
  const auto resumed = dir / "resumed.h5";
  {
    H5mdWriter w(straight, n, metadata());
    run(w, n, 0, 12);
  }
  H5mdCounts counts;
  {
    H5mdWriter w(resumed, n, metadata());
    run(w, n, 0, 5);
    w.flush();
    counts = w.counts();
    run(w, n, 5, 9);
    w.append_observable("late_observable", 9999, 1.0, 3.0);
  }
  {
    auto w = H5mdWriter::resume(resumed, n, counts);
    EXPECT_EQ(w.counts(), counts);
    EXPECT_FALSE(std::filesystem::exists(resumed.string() + ".tmp"));
    run(w, n, 5, 12);
  }
  std::string out;
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;
  check_with_h5py(resumed, expected(n, 12), dir);

  // A checkpoint newer than the file is refused, and the file is left alone.
  H5mdCounts future = counts;
  future.frames = 100;
  try {
    H5mdWriter::resume(resumed, n, future);
    FAIL();
  } catch (const H5mdError& e) {
    EXPECT_NE(std::string(e.what()).find("the checkpoint expects 100"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;
}

// A full disk after the checkpoint: the file ends where the last successful write ended, short
// of the end its superblock records (HDF5 alone refuses to open it: "truncated file"). Resume
// with the size recorded at the checkpoint pads it and continues to the uninterrupted content;
// a file shorter than at the checkpoint is refused as damaged, before HDF5 sees it.
TEST(IoH5md, ResumeAfterAWriteCutTheFileShort) {
  TempDir dir;
  constexpr std::size_t n = 200;  // frames of 200 * 3 * 20 bytes: the file grows per frame
  const auto straight = dir / "straight.h5";
  const auto resumed = dir / "resumed.h5";
  {
    H5mdWriter w(straight, n, metadata());
    run(w, n, 0, 60);
  }
  H5mdCounts counts;
  std::uint64_t bytes = 0;
  {
    H5mdWriter w(resumed, n, metadata());
    run(w, n, 0, 5);
    w.sync();
    counts = w.counts();
    bytes = std::filesystem::file_size(resumed);
    run(w, n, 5, 40);  // 18 frames after the checkpoint
  }
  const std::uint64_t full = std::filesystem::file_size(resumed);
  ASSERT_GT(full, bytes + 10 * n * 3 * 20) << "the frames after the checkpoint did not grow it";
  const auto copy = dir / "copy.h5";
  std::filesystem::copy_file(resumed, copy);

  // Shorter than at the checkpoint: refused, naming the file and both sizes; left alone.
  std::filesystem::resize_file(copy, bytes - 1);
  try {
    H5mdWriter::resume(copy, n, counts, bytes);
    FAIL() << "a file shorter than at the checkpoint was accepted";
  } catch (const H5mdError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(copy.string()), std::string::npos) << what;
    EXPECT_NE(what.find("shorter (" + std::to_string(bytes - 1) + " bytes)"), std::string::npos)
        << what;
  }
  EXPECT_EQ(std::filesystem::file_size(copy), bytes - 1);

  // Cut exactly where it was at the checkpoint (everything later lost): resumes.
  std::filesystem::resize_file(resumed, bytes);
  {
    auto w = H5mdWriter::resume(resumed, n, counts, bytes);
    EXPECT_EQ(w.counts(), counts);
    run(w, n, 5, 60);
  }
  std::string out;
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;
  check_with_h5py(resumed, expected(n, 60), dir);
}

TEST(IoH5md, TruncateToStep) {
  TempDir dir;
  constexpr std::size_t n = 4;
  const auto straight = dir / "straight.h5";
  const auto resumed = dir / "resumed.h5";
  {
    H5mdWriter w(straight, n, metadata());
    run(w, n, 0, 10);
  }
  {
    H5mdWriter w(resumed, n, metadata());
    run(w, n, 0, 9);
  }
  {
    // Checkpoint at step 2000: frames at steps 0, 1000, 2000 and samples 0..4 (steps 0..2000).
    auto w = H5mdWriter::open_existing(resumed, n);
    w.truncate_to_step(2000);
    EXPECT_EQ(w.frames(), 3u);
    EXPECT_EQ(w.samples("T"), 5u);
    run(w, n, 5, 10);
  }
  std::string out;
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;
}

TEST(IoH5md, RefusesWhatDoesNotFit) {
  TempDir dir;
  const auto p = dir / "t.h5";
  {
    H5mdWriter w(p, 5, metadata());
    w.append_frame(frame(5, 0));
    w.append_observable("T", 0, 0.0, 1.0);
    EXPECT_THROW(w.append_frame(frame(4, 1)), H5mdError);
    try {
      w.append_observable("T", 1, 0.1, std::vector<double>{1.0, 2.0});
      FAIL();
    } catch (const H5mdError& e) {
      EXPECT_NE(std::string(e.what()).find("observable 'T' has 1 value per sample"),
                std::string::npos)
          << e.what();
    }
    EXPECT_THROW(w.append_observable("bad/name", 0, 0.0, 1.0), H5mdError);
    H5mdCounts too_many;
    too_many.frames = 2;
    try {
      w.truncate(too_many);
      FAIL();
    } catch (const H5mdError& e) {
      EXPECT_NE(std::string(e.what()).find("the checkpoint expects 2"), std::string::npos)
          << e.what();
    }
  }
  try {
    H5mdWriter::open_existing(p, 6);
    FAIL();
  } catch (const H5mdError& e) {
    EXPECT_NE(std::string(e.what()).find("holds 5 particles, the run has 6"), std::string::npos)
        << e.what();
  }
  test::spit(dir / "junk.h5", "not hdf5 at all");
  try {
    H5mdWriter::open_existing(dir / "junk.h5", 5);
    FAIL();
  } catch (const H5mdError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.h5: not an HDF5 file"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(H5mdWriter(dir / "no-dir" / "t.h5", 5, metadata()), H5mdError);
}

TEST(IoH5md, CountsSerializeRoundTrip) {
  H5mdCounts c;
  c.frames = 12;
  c.observables = {{"T", 340}, {"mode_ux_amp", 339}};
  EXPECT_EQ(H5mdCounts::parse(c.serialize()), c);
  EXPECT_THROW(H5mdCounts::parse("T 3\n"), H5mdError);
}

}  // namespace
}  // namespace granshear::io

namespace granshear::io {
namespace {

// The H5MD author is a person: the configured name, else $GRANSHEAR_AUTHOR, else the login name.
TEST(IoH5md, AuthorFromConfigurationThenEnvironment) {
  const char* saved = std::getenv("GRANSHEAR_AUTHOR");
  const std::string keep = saved ? saved : "";
  EXPECT_EQ(h5md_author("A. Person"), "A. Person");
  ::setenv("GRANSHEAR_AUTHOR", "B. Person", 1);
  EXPECT_EQ(h5md_author(""), "B. Person");
  EXPECT_EQ(h5md_author("A. Person"), "A. Person");
  ::unsetenv("GRANSHEAR_AUTHOR");
  const std::string login = h5md_author("");
  EXPECT_FALSE(login.empty());
  EXPECT_NE(login, "granshear");
  if (saved) ::setenv("GRANSHEAR_AUTHOR", keep.c_str(), 1);
}

// A file written before the per-frame shear rate, stage and alpha existed: appending in place is
// refused with a message, and resume() rebuilds it with the elements added (stage -1, alpha and
// shear rate NaN for the old frames), after which frames append as usual.
TEST(IoH5md, ResumeAddsThePerFrameElementsToAnOlderFile) {
  TempDir dir;
  constexpr std::size_t n = 4;
  const auto p = dir / "old.h5";
  std::string saved;
  {
    H5mdWriter w(p, n, metadata());
    run(w, n, 0, 4);  // frames 0 and 1
    saved = w.counts().serialize();
  }
  std::string out;
  ASSERT_EQ(test::run(kPython +
                          " -c \"import h5py,sys; f=h5py.File(sys.argv[1],'a'); "
                          "p=f['particles/all']; del p['stage']; del p['alpha']; "
                          "del p['lees_edwards/shear_rate']\" " +
                          p.string(),
                      &out),
            0)
      << out;
  {
    auto w = H5mdWriter::open_existing(p, n);
    try {
      w.append_frame(frame(n, 2), info(2));
      ADD_FAILURE() << "appended to a file without the per-frame elements";
    } catch (const H5mdError& e) {
      EXPECT_NE(std::string(e.what()).find("older granshear"), std::string::npos) << e.what();
    }
  }
  {
    auto w = H5mdWriter::resume(p, n, H5mdCounts::parse(saved));
    EXPECT_EQ(w.frames(), 2u);
    w.append_frame(frame(n, 2), info(2));
  }
  ASSERT_EQ(test::run(kPython +
                          " -c \"import h5py,sys,math; f=h5py.File(sys.argv[1]); "
                          "p=f['particles/all']; s=list(p['stage/value'][()]); "
                          "a=p['alpha/value'][()]; r=p['lees_edwards/shear_rate/value'][()]; "
                          "assert s==[-1,-1,1], s; assert math.isnan(a[0]) and a[2]==0.9, a; "
                          "assert math.isnan(r[1,0]) and r[2,0]==0.2, r\" " +
                          p.string(),
                      &out),
            0)
      << out;
}

// Hard disks (docs/two-dimensions.md): the 2-D layout (box dimension 2, two columns of position,
// velocity and image, 2 x 2 edges) and a resume that rebuilds it to the uninterrupted content.
Snapshot disk_frame(std::size_t n, int k) {
  Snapshot s = frame(n, k);
  for (std::size_t i = 0; i < n; ++i) {
    s.r[i].z = 0.0;
    s.v[i].z = 0.0;
    s.image[i][2] = 0;
  }
  return s;
}

void run_disks(H5mdWriter& w, std::size_t n, int from, int to) {
  for (int k = from; k < to; ++k) {
    observe(w, k);
    if (k % 2 == 0) w.append_frame(disk_frame(n, k / 2), info(k / 2));
  }
}

TEST(IoH5md, TwoDimensionalLayoutAndResume) {
  TempDir dir;
  constexpr std::size_t n = 5;
  const auto straight = dir / "straight.h5";
  const auto resumed = dir / "resumed.h5";
  auto meta = metadata();
  meta.dimension = 2;
  {
    H5mdWriter w(straight, n, meta);
    run_disks(w, n, 0, 12);
  }
  const auto s3 = disk_frame(n, 5);  // the last frame
  std::string expect_r = "[", expect_img = "[";
  for (std::size_t i = 0; i < n; ++i) {
    expect_r += "[" + format_shortest(s3.r[i].x) + "," + format_shortest(s3.r[i].y) + "],";
    expect_img +=
        "[" + std::to_string(s3.image[i][0]) + "," + std::to_string(s3.image[i][1]) + "],";
  }
  expect_r += "]";
  expect_img += "]";
  std::string out;
  EXPECT_EQ(
      test::run(kPython +
                    " -c \"import h5py,sys,numpy as np; f=h5py.File(sys.argv[1]); "
                    "p=f['particles/all']; b=p['box']; "
                    "assert int(b.attrs['dimension'])==2, b.attrs['dimension']; "
                    "assert [x.decode() for x in b.attrs['boundary']]==['periodic']*2; "
                    "assert p['position/value'].shape==(6,5,2); "
                    "assert p['velocity/value'].shape==(6,5,2); "
                    "assert p['image/value'].shape==(6,5,2); "
                    "e=p['box/edges/value']; assert e.shape==(6,2,2); "
                    "assert (e[5]==[[5,0],[p['lees_edwards/offset/value'][5,0],5]]).all(); "
                    "assert (p['position/value'][5]==np.array(" +
                    expect_r + ")).all(); assert (p['image/value'][5]==np.array(" + expect_img +
                    ")).all(); assert 'angular_velocity' not in p\" " + straight.string(),
                &out),
      0)
      << out;

  H5mdCounts counts;
  {
    H5mdWriter w(resumed, n, meta);
    run_disks(w, n, 0, 5);
    w.sync();
    counts = w.counts();
    run_disks(w, n, 5, 9);
  }
  {
    auto w = H5mdWriter::resume(resumed, n, counts);
    EXPECT_EQ(w.counts(), counts);
    run_disks(w, n, 5, 12);
  }
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;
  {  // open_existing takes the dimension from the file
    auto w = H5mdWriter::open_existing(resumed, n);
    w.truncate(counts);
    run_disks(w, n, 5, 12);
  }
  EXPECT_TRUE(same_content(straight, resumed, &out)) << out;

  auto bad = meta;
  bad.dimension = 4;
  EXPECT_THROW(H5mdWriter(dir / "bad.h5", n, bad), H5mdError);
  bad.dimension = 2;
  bad.angular_velocity = true;
  EXPECT_THROW(H5mdWriter(dir / "bad2.h5", n, bad), H5mdError);
}

}  // namespace
}  // namespace granshear::io
