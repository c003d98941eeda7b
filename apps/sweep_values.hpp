#pragma once
// Reading the values of a sweep file: every problem names the key, the value and what is allowed
// (and where in the file), as SweepError; the sweep command exits 2 with its message.
#include <toml++/toml.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace granshear::apps::sweep {

constexpr int kUsageExit = 2;

class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// " (at file:line:col)" of a node, or "" where it has no source.
std::string where(const toml::node& n);
// "string 'x'", "integer 3", "an array", ... for messages.
std::string describe(const toml::node& n);
// Throws SweepError("sweep: " + message + where(*at)).
[[noreturn]] void fail(const std::string& message, const toml::node* at = nullptr);

// Every key of t must be one of `allowed` (else: the allowed keys and the nearest one).
void check_keys(const toml::table& t, const std::string& section,
                const std::vector<std::string>& allowed);
double number_value(const toml::node& n, const std::string& key);         // finite
std::int64_t integer_value(const toml::node& n, const std::string& key);  // whole
// A value or an array of values (grid axes, selectors): the nodes with their display keys.
std::vector<std::pair<const toml::node*, std::string>> value_list(const toml::node& n,
                                                                  const std::string& key);
double alpha_value(const toml::node& n, const std::string& key);            // (0, 1]
double density_value(const toml::node& n, const std::string& key);          // (0, kMaxDensity]
std::int64_t particles_value(const toml::node& n, const std::string& key);  // 1 .. 2^31 - 1
// seeds = 3 (replicas 1, 2, 3) or seeds = [1, 2, 5] (these replica numbers).
std::vector<std::int64_t> seeds_value(const toml::node& n, const std::string& key);

}  // namespace granshear::apps::sweep
