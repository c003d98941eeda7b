// Mixtures in extended XYZ (docs/mixtures.md, docs/output-formats.md): a snapshot with
// per-grain diameters and species writes each grain's radius and the species name S<k>, and
// mixture_state_from_xyz() reads them back exactly (masses from the mass law).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/mixture_xyz.hpp"
#include "io/xyz.hpp"

namespace granshear::io {
namespace {

Snapshot mixture_snapshot() {
  Snapshot s;
  s.L = 10;
  s.time = 1.5;
  for (int i = 0; i < 4; ++i) {
    s.r.push_back({-4.0 + 2 * i, 0.5 * i, -1.0});
    s.v.push_back({0.1 * i, -0.2, 0.3});
    s.image.push_back({0, 0, 0});
    s.diameter.push_back(i % 2 ? 0.6 : 1.0 / 3.0);
    s.mass.push_back(1.0);
    s.species.push_back(i % 2);
  }
  return s;
}

TEST(IoXyzMixture, RadiusAndSpeciesRoundTrip) {
  const Snapshot s = mixture_snapshot();
  const std::string text = format_xyz(s);
  EXPECT_NE(text.find("\nS1 "), std::string::npos) << text;
  const XyzFrame f = parse_xyz_frame(text, "mixture.xyz");
  ASSERT_EQ(f.radius.size(), 4u);
  const SystemState st = mixture_state_from_xyz(f);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(st.diameter[i], s.diameter[i]) << i;  // %.17g: exact
    EXPECT_EQ(st.species[i], s.species[i]) << i;
    EXPECT_DOUBLE_EQ(st.mass[i], std::pow(s.diameter[i], 3)) << i;
    EXPECT_EQ(st.r[i], s.r[i]) << i;
  }
}

TEST(IoXyzMixture, IdenticalSpheresAreWrittenAsBefore) {
  Snapshot s = mixture_snapshot();
  s.diameter.clear();
  s.mass.clear();
  s.species.clear();
  const std::string text = format_xyz(s);
  EXPECT_EQ(text.find("\nS1 "), std::string::npos);
  const XyzFrame f = parse_xyz_frame(text, "smooth.xyz");
  for (double r : f.radius) EXPECT_EQ(r, 0.5);
}

TEST(IoXyzMixture, NonPositiveRadiusIsRefused) {
  Snapshot s = mixture_snapshot();
  s.diameter[2] = 0;
  const XyzFrame f = parse_xyz_frame(format_xyz(s), "bad.xyz");
  EXPECT_THROW(mixture_state_from_xyz(f), XyzError);
}

}  // namespace
}  // namespace granshear::io
