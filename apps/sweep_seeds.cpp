#include "sweep_seeds.hpp"

#include "io/number_format.hpp"

namespace granshear::apps::sweep {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001B3ull;
  }
  return h;
}

// The run's parameters as text: the key of the seed and (with other separators) of the run id.
namespace {
std::string point_key(std::int64_t N, double density, double alpha, std::int64_t replica) {
  return "N=" + std::to_string(N) + ",density=" + io::format_shortest(density) +
         ",alpha=" + io::format_shortest(alpha) + ",replica=" + std::to_string(replica);
}
}  // namespace

// seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(key)) mod 2^53, key = point_key(...).
// Deterministic, independent of the order of the points and of the other points of the sweep;
// distinct seeds are checked for the whole table (a coincidence, probability ~ runs^2 / 2^54,
// stops the sweep with an error). 2^53: exact in JSON readers and doubles.
const char* const kSeedRule =
    "seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(\"N=<N>,density=<density>,alpha=<alpha>,"
    "replica=<replica>\")) mod 2^53, numbers in shortest round-trip decimal form";

std::uint64_t derive_seed(std::uint64_t base_seed, std::int64_t N, double density, double alpha,
                          std::int64_t replica) {
  return splitmix64(splitmix64(base_seed) ^ fnv1a64(point_key(N, density, alpha, replica))) &
         ((std::uint64_t{1} << 53) - 1);
}

std::uint64_t derive_melt_seed(std::uint64_t base_seed, std::int64_t N, double density,
                               std::int64_t replica) {
  const std::string key = "N=" + std::to_string(N) + ",density=" + io::format_shortest(density) +
                          ",replica=" + std::to_string(replica);
  return splitmix64(splitmix64(base_seed) ^ fnv1a64(key)) & ((std::uint64_t{1} << 53) - 1);
}

// Appended piece by piece: GCC 12 reports a false -Wrestrict for "literal" + std::string&&.
std::string run_id(std::int64_t N, double density, double alpha, std::int64_t replica) {
  std::string id = "N";
  id += std::to_string(N);
  id += "_n" + io::format_shortest(density);
  id += "_a" + io::format_shortest(alpha);
  id += "_r" + std::to_string(replica);
  return id;
}

std::string melt_id(std::int64_t N, double density, std::int64_t replica) {
  std::string id = "N";
  id += std::to_string(N);
  id += "_n" + io::format_shortest(density);
  id += "_r" + std::to_string(replica);
  return id;
}

// seed of a shared melt: the rule of derive_seed without alpha (key "N=<N>,density=<density>,
// replica=<replica>"), so that every alpha of one replica starts from the same melt.
const char* const kMeltSeedRule =
    "with [melt] reuse: seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(\"N=<N>,density="
    "<density>,replica=<replica>\")) mod 2^53, shared by every alpha of that replica";
}  // namespace granshear::apps::sweep
