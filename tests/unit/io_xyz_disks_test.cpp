// Hard-disk states from extended XYZ (docs/two-dimensions.md): read_xyz_frame(path, 2) accepts
// the pbc="T T F" that 2-D snapshots carry and keeps the plane z = 0 (also for a file without
// Origin), and refuses a grain off that plane; the 3-D reader still refuses pbc "T T F".
#include <gtest/gtest.h>

#include <string>

#include "io/xyz.hpp"

namespace granshear::io {
namespace {

const std::string kHead =
    "2\nLattice=\"6 0 0 1.5 6 0 0 0 6\" Properties=species:S:1:pos:R:3:velo:R:3 ";

TEST(IoXyzDisks, TwoDimensionalSnapshotRoundTrip) {
  Snapshot s;
  s.L = 6;
  s.offset = 1.5;
  s.shear_rate = 0.2;
  s.r = {{-1.0, 0.5, 0.0}, {2.0, -2.5, 0.0}};
  s.v = {{0.1, -0.3, 0.0}, {-0.1, 0.3, 0.0}};
  s.image = {{0, 0, 0}, {0, 0, 0}};
  XyzOptions opt;
  opt.dimension = 2;
  const std::string text = format_xyz(s, {}, opt);
  ASSERT_NE(text.find("pbc=\"T T F\""), std::string::npos);
  const Snapshot back = parse_xyz_frame(text, "disks.xyz", 2).snapshot;
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.r[i], s.r[i]);
    EXPECT_EQ(back.v[i], s.v[i]);
  }
  EXPECT_EQ(back.offset, 1.5);
  // The 3-D reader refuses it (not periodic in z).
  EXPECT_THROW(parse_xyz_frame(text, "disks.xyz"), XyzError);
}

TEST(IoXyzDisks, NoOriginKeepsThePlane) {
  // ASE writes no Origin: x and y are shifted to the centred cell, z stays 0.
  const std::string text = kHead + "pbc=\"T T F\"\nA 1 1 0 0 0 0\nA 4 5 0 0 0 0\n";
  const Snapshot s = parse_xyz_frame(text, "ase.xyz", 2).snapshot;
  EXPECT_EQ(s.r[0].z, 0.0);
  EXPECT_EQ(s.r[1].z, 0.0);
  EXPECT_DOUBLE_EQ(s.r[0].y, 1 - 3.0);
}

TEST(IoXyzDisks, GrainOffThePlaneIsRefused) {
  const std::string text = kHead + "pbc=\"T T F\"\nA 1 1 0 0 0 0\nA 4 5 0.25 0 0 0\n";
  try {
    parse_xyz_frame(text, "bad.xyz", 2);
    ADD_FAILURE() << "expected an XyzError";
  } catch (const XyzError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("xyz bad.xyz:4: particle 1 has z = 0.25"), std::string::npos) << m;
    EXPECT_NE(m.find("plane z = 0"), std::string::npos) << m;
  }
  const std::string vz = kHead + "pbc=\"T T F\"\nA 1 1 0 0 0 0.5\nA 4 5 0 0 0 0\n";
  EXPECT_THROW(parse_xyz_frame(vz, "vz.xyz", 2), XyzError);
  // Not periodic in x: refused in 2-D too.
  const std::string px = kHead + "pbc=\"F T F\"\nA 1 1 0 0 0 0\nA 4 5 0 0 0 0\n";
  EXPECT_THROW(parse_xyz_frame(px, "px.xyz", 2), XyzError);
}

}  // namespace
}  // namespace granshear::io
