// Mixtures in extended XYZ (docs/mixtures.md, docs/output-formats.md): a snapshot with
// per-grain diameters, masses and species writes each grain's radius, its mass (masses:R:1),
// its species label (species_index:I:1) and a chemical symbol as the species name (so that ASE
// reads the file), and mixture_state_from_xyz() reads them back exactly; files without the mass
// and label columns (species names S<k>) take the masses from the mass law.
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
    s.mass.push_back(i % 2 ? 0.35 : 1.0);
    s.species.push_back(i % 2);
  }
  return s;
}

TEST(IoXyzMixture, RadiusMassAndSpeciesRoundTrip) {
  const Snapshot s = mixture_snapshot();
  const std::string text = format_xyz(s);
  EXPECT_NE(text.find("radius:R:1:masses:R:1:species_index:I:1 "), std::string::npos) << text;
  EXPECT_NE(text.find("\nHe "), std::string::npos) << text;  // species 1: atomic number 2
  EXPECT_NE(text.find("\nH "), std::string::npos) << text;   // species 0
  const XyzFrame f = parse_xyz_frame(text, "mixture.xyz");
  ASSERT_EQ(f.radius.size(), 4u);
  ASSERT_EQ(f.mass.size(), 4u);
  ASSERT_EQ(f.species_index.size(), 4u);
  const SystemState st = mixture_state_from_xyz(f);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(st.diameter[i], s.diameter[i]) << i;  // %.17g: exact
    EXPECT_EQ(st.species[i], s.species[i]) << i;
    EXPECT_EQ(st.mass[i], s.mass[i]) << i;
    EXPECT_EQ(st.r[i], s.r[i]) << i;
  }
}

TEST(IoXyzMixture, OlderFilesTakeMassesFromTheMassLaw) {
  // No masses or species_index column: species from S<k>, masses d^3.
  const std::string text =
      "2\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1\n"
      "S0 0 0 0 0 0 0 0.5\nS1 2 0 0 0 0 0 0.25\n";
  const SystemState st = mixture_state_from_xyz(parse_xyz_frame(text, "old.xyz"));
  ASSERT_EQ(st.species.size(), 2u);
  EXPECT_EQ(st.species[0], 0);
  EXPECT_EQ(st.species[1], 1);
  EXPECT_EQ(st.mass[0], 1.0);
  EXPECT_EQ(st.mass[1], 0.125);
}

TEST(IoXyzMixture, ContinuousDistributionHasNoLabels) {
  Snapshot s = mixture_snapshot();
  s.species.assign(4, -1);
  const std::string text = format_xyz(s);
  EXPECT_NE(text.find("\nAr "), std::string::npos) << text;
  const SystemState st = mixture_state_from_xyz(parse_xyz_frame(text, "cont.xyz"));
  EXPECT_TRUE(st.species.empty());
  EXPECT_EQ(st.mass[1], 0.35);
}

TEST(IoXyzMixture, IdenticalSpheresAreWrittenAsBefore) {
  Snapshot s = mixture_snapshot();
  s.diameter.clear();
  s.mass.clear();
  s.species.clear();
  const std::string text = format_xyz(s);
  EXPECT_EQ(text.find("\nS1 "), std::string::npos);
  EXPECT_EQ(text.find("masses"), std::string::npos);
  EXPECT_NE(text.find("radius:R:1 Time="), std::string::npos);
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
