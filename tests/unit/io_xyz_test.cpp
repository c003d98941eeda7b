#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "io/xyz.hpp"
#include "io_test_support.hpp"

namespace granshear::io {
namespace {

using test::slurp;
using test::spit;
using test::TempDir;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

Snapshot random_snapshot(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> g(0.0, 1.0);
  Snapshot s;
  s.L = 7.368062997280773;  // (100 / 0.25)^(1/3)
  s.shear_rate = 0.31830988618379069;
  s.offset = 2.718281828459045;
  s.time = 1234.5678901234567;
  s.collisions = 123456789012ull;
  for (std::size_t i = 0; i < n; ++i) {
    s.r.push_back({u(rng) * s.L, u(rng) * s.L, u(rng) * s.L});
    s.v.push_back({g(rng), g(rng), g(rng)});
    s.image.push_back({0, 0, 0});
  }
  // Awkward values that must survive exactly.
  s.r[0] = {-0.5 * s.L, -0.0, 1e-300};
  s.v[0] = {-0.0, 5e-324, 1.7976931348623157e308};
  return s;
}

void expect_identical(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bits(a.L, b.L));
  EXPECT_TRUE(same_bits(a.shear_rate, b.shear_rate));
  EXPECT_TRUE(same_bits(a.offset, b.offset));
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_EQ(a.collisions, b.collisions);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(same_bits(a.r[i][k], b.r[i][k])) << "r " << i << " " << k;
      ASSERT_TRUE(same_bits(a.v[i][k], b.v[i][k])) << "v " << i << " " << k;
    }
  }
}

TEST(IoXyz, RoundTripIsBitExact) {
  TempDir dir;
  const auto s = random_snapshot(500, 1);
  const auto p = dir / "snap.xyz";
  write_xyz(p, s, {{"Stage", "production"}, {"T", "1.25"}, {"Note", "two words"}});
  const auto f = read_xyz_frame(p);
  expect_identical(s, f.snapshot);
  ASSERT_NE(f.find("Stage"), nullptr);
  EXPECT_EQ(*f.find("Stage"), "production");
  EXPECT_EQ(*f.find("Note"), "two words");
  ASSERT_EQ(f.radius.size(), 500u);
  EXPECT_EQ(f.radius[3], 0.5);
  EXPECT_EQ(f.species[7], "Ar");
  EXPECT_FALSE(std::filesystem::exists(p.string() + ".tmp"));
  // format_xyz gives the same text as the streamed writer.
  EXPECT_EQ(format_xyz(s, {{"Stage", "production"}, {"T", "1.25"}, {"Note", "two words"}}),
            slurp(p));
}

TEST(IoXyz, CommentLineFollowsExtendedXyz) {
  Snapshot s;
  s.L = 8;
  s.offset = 2;
  s.shear_rate = 0.5;
  s.time = 1.5;
  s.collisions = 1000;
  s.r = {{0.25, -0.5, 1}};
  s.v = {{1, 2, 3}};
  const std::string text = format_xyz(s);
  const auto nl1 = text.find('\n');
  const auto nl2 = text.find('\n', nl1 + 1);
  EXPECT_EQ(text.substr(0, nl1), "1");
  EXPECT_EQ(text.substr(nl1 + 1, nl2 - nl1 - 1),
            "Lattice=\"8 0 0 2 8 0 0 0 8\" Origin=\"-5 -4 -4\" "
            "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time=1.5 Collisions=1000 "
            "ShearRate=0.5 LeesEdwardsOffset=2 pbc=\"T T T\"");
  EXPECT_EQ(text.substr(nl2 + 1), "Ar 0.25 -0.5 1 1 2 3 0.5\n");
}

TEST(IoXyz, ExtraKeysAreValidated) {
  const auto s = random_snapshot(3, 2);
  EXPECT_THROW(format_xyz(s, {{"Lattice", "x"}}), XyzError);
  EXPECT_THROW(format_xyz(s, {{"bad key", "x"}}), XyzError);
  XyzOptions opt;
  opt.species = "two words";
  EXPECT_THROW(format_xyz(s, {}, opt), XyzError);
}

TEST(IoXyz, ReadsForeignFilesWithUncentredCell) {
  // As ASE writes it: no Origin, positions in [0, L), momenta column (mass 1).
  TempDir dir;
  const auto p = dir / "ase.xyz";
  spit(p,
       "2\n"
       "Lattice=\"4.0 0.0 0.0 0.0 4.0 0.0 0.0 0.0 4.0\" Properties=species:S:1:pos:R:3:momenta:R:3 "
       "pbc=\"T T T\"\n"
       "H 0.5 1.0 3.5 0.1 0.2 0.3\n"
       "H 3.0 2.0 0.0 -1 -2 -3\n");
  const auto s = read_xyz(p);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.L, 4.0);
  EXPECT_EQ(s.r[0], (Vec3{-1.5, -1.0, 1.5}));
  EXPECT_EQ(s.r[1], (Vec3{1.0, 0.0, -2.0}));
  EXPECT_EQ(s.v[1], (Vec3{-1, -2, -3}));
  EXPECT_EQ(s.time, 0.0);
  EXPECT_EQ(s.collisions, 0u);
}

TEST(IoXyz, WrapsGrainsOutsideTheCellWithLeesEdwards) {
  Snapshot s;
  s.L = 10;
  s.offset = 3;
  s.shear_rate = 0.1;
  s.r = {{1, 5.5, 0}};  // above the top face
  s.v = {{0, 0, 0}};
  const auto f = parse_xyz_frame(format_xyz(s), "mem");
  // y -> y - L, x -> x - offset, v_x -> v_x - a L
  EXPECT_DOUBLE_EQ(f.snapshot.r[0].y, -4.5);
  EXPECT_DOUBLE_EQ(f.snapshot.r[0].x, -2.0);
  EXPECT_DOUBLE_EQ(f.snapshot.v[0].x, -1.0);
  EXPECT_EQ(f.snapshot.image[0][1], 1);
}

void expect_error(const std::string& text, const std::string& what) {
  try {
    parse_xyz_frame(text, "/d/in.xyz");
    ADD_FAILURE() << "expected an error containing '" << what << "'";
  } catch (const XyzError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(IoXyz, ClearErrorsWithFileAndLine) {
  const std::string lattice = "Lattice=\"4 0 0 0 4 0 0 0 4\" ";
  const std::string props = "Properties=species:S:1:pos:R:3:velo:R:3";
  expect_error("", "xyz /d/in.xyz:1: empty file");
  expect_error("abc\n", "xyz /d/in.xyz:1: expected the number of particles");
  expect_error("2\n" + props + "\nA 0 0 0 0 0 0\nA 1 1 1 0 0 0\n", ":2: no Lattice");
  expect_error("1\nLattice=\"4 0 0 0 4 0 0 0\" " + props + "\nA 0 0 0 0 0 0\n",
               "must hold 9 numbers");
  expect_error("1\nLattice=\"4 0 0 0 5 0 0 0 4\" " + props + "\nA 0 0 0 0 0 0\n",
               "is not a cube of side L");
  expect_error("1\n" + lattice + "Properties=species:S:1:pos:R:3\nA 0 0 0\n", "no velo:R:3 column");
  expect_error("3\n" + lattice + props + "\nA 0 0 0 0 0 0\nA 1 1 1 0 0 0\n",
               ":4: file ends after 2 of 3 particle lines");
  expect_error("2\n" + lattice + props + "\nA 0 0 0 0 0 0\nA 1 1 1 0 0\n",
               "xyz /d/in.xyz:4: particle 1: expected 7 columns");
  expect_error("1\n" + lattice + props + "\nA 0 zero 0 0 0 0\n",
               "xyz /d/in.xyz:3: particle 0: pos component 1 'zero' is not a finite number");
  expect_error("1\n" + lattice + props + " Time=soon\nA 0 0 0 0 0 0\n", "Time=soon");
  expect_error("1\n" + lattice + props + " pbc=\"T T F\"\nA 0 0 0 0 0 0\n", "periodic");
  expect_error("1\n" + lattice + "Properties=pos:Q:3\nA 0 0 0\n", "type 'Q'");
  // Found by fuzz_xyz: a coordinate of 8.6e17 overflowed the int32 image counters (undefined
  // behaviour) instead of being refused.
  expect_error("1\n" + lattice + props + "\nA 858353851583888194 0 0 0 0 0\n",
               "xyz /d/in.xyz:3: particle 0 lies more than 10^6 box lengths outside the cell");
}

TEST(IoXyz, HugeLeesEdwardsOffsetCountsOnlyWholeBoxes) {
  // The offset matters modulo L: 1e300 (any finite value is accepted) must not overflow the
  // image counters of a grain wrapped through y (UBSan would stop this test, -fno-sanitize-
  // recover); the grain lands in the cell.
  const std::string text =
      "1\nLattice=\"4 0 0 0 4 0 0 0 4\" Origin=\"-2 -2 -2\" "
      "Properties=species:S:1:pos:R:3:velo:R:3 LeesEdwardsOffset=1e300\nA 0.5 2.5 0 0 0 0\n";
  const auto f = parse_xyz_frame(text, "mem");
  const Vec3 r = f.snapshot.r[0];
  EXPECT_TRUE(r.x >= -2 && r.x < 2 && r.y >= -2 && r.y < 2 && r.z >= -2 && r.z < 2);
  EXPECT_DOUBLE_EQ(r.y, -1.5);
  EXPECT_EQ(f.snapshot.image[0][1], 1);
}

TEST(IoXyz, MissingFileIsNamed) {
  try {
    read_xyz("/nonexistent/dir/state.xyz");
    FAIL();
  } catch (const XyzError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/state.xyz: No such file"),
              std::string::npos)
        << e.what();
  }
}

// The comment line must be parseable by an extended-XYZ key=value reader such as ASE's: check
// it with Python's shlex, which splits quoted values the same way.
TEST(IoXyz, CommentLineParsesWithPythonShlex) {
  TempDir dir;
  const auto p = dir / "snap.xyz";
  write_xyz(p, random_snapshot(4, 3), {{"Stage", "warm up"}});
  const std::string script = std::string(GRANSHEAR_PYTHON_EXECUTABLE) +
                             " -c \"import shlex,sys; l=open(sys.argv[1]).read().split('\\n'); "
                             "d=dict(t.split('=',1) for t in shlex.split(l[1])); "
                             "lat=[float(x) for x in d['Lattice'].split()]; "
                             "assert len(lat)==9 and lat[3]==float(d['LeesEdwardsOffset']); "
                             "assert d['Stage']=='warm up' and d['pbc']=='T T T'; "
                             "assert d['Properties']=='species:S:1:pos:R:3:velo:R:3:radius:R:1'; "
                             "assert len(l[2].split())==8; print('ok')\" " +
                             p.string();
  std::string out;
  EXPECT_EQ(test::run(script, &out), 0) << out;
}

}  // namespace
}  // namespace granshear::io
