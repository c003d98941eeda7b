// Mutation smoke test of the three readers that take user files (configuration, XYZ state,
// checkpoint): thousands of damaged inputs must each either parse or be refused with an
// io::Error; never crash, hang or throw anything else. (The libFuzzer targets of issue 8 go
// further; this runs in every test pass.)
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "io/checkpoint_file.hpp"
#include "io/config.hpp"
#include "io/xyz.hpp"

namespace granshear::io {
namespace {

std::string mutate(std::string s, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> op(0, 5), byte(0, 255);
  const int n = 1 + static_cast<int>(rng() % 4);
  for (int k = 0; k < n; ++k) {
    const std::size_t at = s.empty() ? 0 : rng() % s.size();
    switch (op(rng)) {
      case 0:  // flip a byte
        if (!s.empty()) s[at] = static_cast<char>(byte(rng));
        break;
      case 1:  // truncate
        s.resize(at);
        break;
      case 2:  // insert a random byte
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), static_cast<char>(byte(rng)));
        break;
      case 3: {  // insert a token that parsers care about
        static const char* tokens[] = {
            "=",  "\"",    "[",   "]", "\n", "[[stage]]\n", "999999999999",
            "-1", "1e400", "nan", "{", ":",  "'",           "\\"};
        s.insert(at, tokens[rng() % (sizeof tokens / sizeof *tokens)]);
        break;
      }
      case 4:  // duplicate a slice
        if (!s.empty()) s.insert(at, s.substr(rng() % s.size(), 16));
        break;
      default:  // delete a slice
        s.erase(at, rng() % 8);
    }
  }
  return s;
}

template <class F>
void fuzz(const std::string& seed_input, int iterations, F&& parse) {
  // GRANSHEAR_FUZZ_SCALE=100 runs a hundred times more cases (by hand, not in CI).
  if (const char* scale = std::getenv("GRANSHEAR_FUZZ_SCALE")) iterations *= std::atoi(scale);
  std::mt19937_64 rng(20240601);
  int accepted = 0, refused = 0;
  for (int i = 0; i < iterations; ++i) {
    const std::string input = mutate(seed_input, rng);
    try {
      parse(input);
      ++accepted;
    } catch (const Error&) {
      ++refused;
    } catch (const std::exception& e) {
      FAIL() << "unexpected " << typeid(e).name() << ": " << e.what() << "\ninput:\n" << input;
    }
  }
  EXPECT_GT(refused, 0);
  ::testing::Test::RecordProperty("accepted", accepted);
}

TEST(IoFuzzSmoke, ConfigParser) {
  const std::string seed = R"([system]
N = 500
density = 0.25
seed = 3
[[stage]]
name = "equilibrate"
collisions = 5e7
[[stage]]
name = "production"
alpha = 0.7
shear_rate = "energy-balance"
time = 100.0
tc = 1e-4
[output]
every_collisions = 1e5
modes = [1, 2, 3]
xyz = false
[engine]
rebase_every_collisions = 1000000
)";
  fuzz(seed, 5000, [](const std::string& s) {
    const RunConfig c = parse_config(s, {}, "fuzz.toml");
    // Whatever is accepted must round-trip.
    if (!(parse_config(to_toml(c)) == c)) throw std::logic_error("round trip differs");
  });
  fuzz(seed, 2000, [&](const std::string& s) { parse_config(seed, {s}, "fuzz.toml"); });
}

TEST(IoFuzzSmoke, XyzReader) {
  Snapshot s;
  s.L = 4;
  s.offset = 1;
  s.shear_rate = 0.5;
  s.r = {{0, 0, 0}, {1, -1, 1.5}, {-2, 1.9, -0.5}};
  s.v = {{1, 2, 3}, {-1, 0, 0.5}, {0, 0, 0}};
  const std::string seed = format_xyz(s, {{"Stage", "two words"}});
  fuzz(seed, 5000, [](const std::string& t) { parse_xyz_frame(t, "fuzz.xyz"); });
}

TEST(IoFuzzSmoke, CheckpointReader) {
  CheckpointBuilder b;
  b.put("n", std::uint64_t{3});
  b.put("r", std::vector<double>{1, 2, 3, 4, 5, 6});
  b.put("config", "[system]\nN = 3\n");
  const std::string seed = b.bytes();
  fuzz(seed, 5000, [](const std::string& t) {
    const auto r = CheckpointReader::from_bytes(t, "fuzz.bin");
    r.get_vector<double>("r");
  });
}

}  // namespace
}  // namespace granshear::io
