#pragma once
// Run ids and derived seeds (docs/cluster.md): functions of a run's parameters only, so adding
// points to a sweep never changes the ids, seeds or results of the runs already in it.
#include <cstdint>
#include <string>

namespace granshear::apps::sweep {

// The rules in words, for sweep.json.
extern const char* const kSeedRule;
extern const char* const kMeltSeedRule;

std::uint64_t splitmix64(std::uint64_t x);
std::uint64_t fnv1a64(const std::string& s);
// seed = splitmix64(splitmix64(base_seed) XOR fnv1a64(key)) mod 2^53, key
// "N=<N>,density=<density>,alpha=<alpha>,replica=<replica>" (numbers as in the id).
std::uint64_t derive_seed(std::uint64_t base_seed, std::int64_t N, double density, double alpha,
                          std::int64_t replica);
// A shared melt's seed: the same without alpha, so every alpha of a replica starts from it.
std::uint64_t derive_melt_seed(std::uint64_t base_seed, std::int64_t N, double density,
                               std::int64_t replica);
// N<N>_n<density>_a<alpha>_r<replica>, numbers in shortest round-trip decimal form.
std::string run_id(std::int64_t N, double density, double alpha, std::int64_t replica);
// N<N>_n<density>_r<replica>.
std::string melt_id(std::int64_t N, double density, std::int64_t replica);

}  // namespace granshear::apps::sweep
