// libFuzzer target: the extended-XYZ state reader, io::parse_xyz_frame (what system.init_file
// reads). Contract (src/io/xyz.hpp): a frame or an io::XyzError; never a crash, a hang, a
// sanitizer report or another exception. A frame that was accepted, written back with
// format_xyz, must read back to the same positions and velocities.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "io/xyz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  granshear::io::XyzFrame f;
  try {
    f = granshear::io::parse_xyz_frame(text, "fuzz.xyz");
  } catch (const granshear::io::Error&) {
    return 0;
  }
  const granshear::Snapshot& s = f.snapshot;
  if (s.r.size() != s.v.size()) std::abort();
  const std::string again = granshear::io::format_xyz(s);
  granshear::io::XyzFrame g;
  try {
    g = granshear::io::parse_xyz_frame(again, "fuzz-roundtrip.xyz");
  } catch (const granshear::io::Error&) {
    std::abort();  // what we write must be readable
  }
  if (g.snapshot.r.size() != s.r.size()) std::abort();
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    // Same bits (17 significant digits), except that NaN != NaN; -0 and 0 compare equal.
    for (int k = 0; k < 3; ++k) {
      const double a = s.r[i][k], b = g.snapshot.r[i][k], u = s.v[i][k], w = g.snapshot.v[i][k];
      if (!(a == b || (a != a && b != b)) || !(u == w || (u != u && w != w))) std::abort();
    }
  }
  return 0;
}
