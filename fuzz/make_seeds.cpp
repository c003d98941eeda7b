// Seed inputs for the fuzzers: make_seeds OUT_DIR writes OUT_DIR/checkpoint/*.bin (containers
// laid out as the run driver writes them: config, driver, engine, particles, events, image,
// last_collision, h5md_counts) and OUT_DIR/xyz/*.xyz (our own snapshots and an ASE-style file).
// fuzz/build_and_run.sh adds examples/*.toml as configuration seeds and, when a granshear
// build is at hand, the checkpoint and a snapshot of a real run.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/xyz.hpp"

namespace fs = std::filesystem;
using namespace granshear;

namespace {

Snapshot small_state(std::size_t n, double L, double a, double offset) {
  Snapshot s;
  s.L = L;
  s.shear_rate = a;
  s.offset = offset;
  s.time = 12.5;
  s.collisions = 4000;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(n);
    s.r.push_back({L * (f - 0.5), L * (0.37 * f - 0.2), L * (0.5 - f) * 0.9});
    s.v.push_back({0.1 + f, -0.3 * f, 0.25 - f});
    s.image.push_back({static_cast<std::int32_t>(i % 3) - 1, 0, 1});
  }
  return s;
}

void write_checkpoint(const fs::path& path, std::size_t n, bool with_h5) {
  io::CheckpointBuilder b;
  b.put("config", std::string("[system]\nN = 108\ndensity = 0.25\n[[stage]]\nalpha = 0.7\n"
                              "collisions = 1000\n"));
  std::array<unsigned char, 296> driver{};
  driver[0] = 1;  // driver format
  b.put("driver", driver);
  if (with_h5) b.put("h5md_counts", std::string("frames 3\nT 10\nmomentum 10\n"));
  std::array<unsigned char, 400> engine{};
  b.put("engine", engine);
  std::vector<std::array<unsigned char, 64>> particles(n);
  std::vector<std::array<unsigned char, 48>> events(n);
  std::vector<std::array<std::int32_t, 3>> image(n, {1, -1, 0});
  std::vector<double> last(n, -1e300);
  for (std::size_t i = 0; i < n; ++i) particles[i][i % 64] = static_cast<unsigned char>(i);
  b.put("particles", particles);
  b.put("events", events);
  b.put("image", image);
  b.put("last_collision", last);
  io::write_file_atomic(path, b.bytes());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  fs::create_directories(out / "checkpoint");
  fs::create_directories(out / "xyz");
  write_checkpoint(out / "checkpoint" / "driver_like_4.bin", 4, true);
  write_checkpoint(out / "checkpoint" / "driver_like_1.bin", 1, false);
  {
    io::CheckpointBuilder b;
    b.put("only", std::uint64_t{42});
    io::write_file_atomic(out / "checkpoint" / "one_value.bin", b.bytes());
  }
  io::write_file_atomic(
      out / "xyz" / "sheared.xyz",
      io::format_xyz(small_state(6, 7.56, 0.8, 1.25), {{"Stage", "production"}, {"Alpha", "0.7"}}));
  io::write_file_atomic(out / "xyz" / "still.xyz", io::format_xyz(small_state(3, 5.0, 0, 0)));
  io::write_file_atomic(out / "xyz" / "ase.xyz",
                        "2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:"
                        "momenta:R:3 pbc=\"T T T\"\nAr 0.5 0.5 0.5 0.1 0 0\n"
                        "Ar 3.5 1.0 2.0 -0.1 0 0\n");
  std::printf("make_seeds: wrote seeds to %s\n", out.c_str());
  return 0;
}
