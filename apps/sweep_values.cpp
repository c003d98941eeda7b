#include "sweep_values.hpp"

#include <algorithm>
#include <cmath>

#include "io/config.hpp"
#include "io/number_format.hpp"

namespace granshear::apps::sweep {

std::string where(const toml::node& n) {
  const toml::source_region& s = n.source();
  if (s.begin.line == 0) return "";
  std::string file = s.path ? *s.path : std::string("<sweep>");
  return " (at " + file + ":" + std::to_string(s.begin.line) + ":" +
         std::to_string(s.begin.column) + ")";
}

std::string describe(const toml::node& n) {
  if (auto s = n.value_exact<std::string>()) return "string '" + *s + "'";
  if (auto i = n.value_exact<std::int64_t>()) return "integer " + std::to_string(*i);
  if (auto d = n.value_exact<double>()) return "number " + io::format_shortest(*d);
  if (auto b = n.value_exact<bool>()) return std::string("boolean ") + (*b ? "true" : "false");
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a date/time";
}

[[noreturn]] void fail(const std::string& message, const toml::node* at) {
  throw SweepError("sweep: " + message + (at ? where(*at) : ""));
}

void check_keys(const toml::table& t, const std::string& section,
                const std::vector<std::string>& allowed) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::string hint = io::did_you_mean(key, allowed);
    fail("unknown key '" + (section.empty() ? key : section + "." + key) + "'; allowed keys in " +
             (section.empty() ? std::string("the sweep file") : "[" + section + "]") + ": " +
             io::join_keys(allowed) + hint,
         &v);
  }
}

double number_value(const toml::node& n, const std::string& key) {
  if (auto i = n.value_exact<std::int64_t>()) return static_cast<double>(*i);
  if (auto d = n.value_exact<double>()) {
    if (!std::isfinite(*d)) fail(key + " = " + io::format_shortest(*d) + " must be finite", &n);
    return *d;
  }
  fail(key + " must be a number, got " + describe(n), &n);
}

std::int64_t integer_value(const toml::node& n, const std::string& key) {
  if (auto i = n.value_exact<std::int64_t>()) return *i;
  if (auto d = n.value_exact<double>()) {
    if (std::isfinite(*d) && *d == std::floor(*d) && std::fabs(*d) < 9.0e15) {
      return static_cast<std::int64_t>(*d);
    }
    fail(key + " = " + io::format_shortest(*d) + " must be a whole number", &n);
  }
  fail(key + " must be an integer, got " + describe(n), &n);
}

std::vector<std::pair<const toml::node*, std::string>> value_list(const toml::node& n,
                                                                  const std::string& key) {
  std::vector<std::pair<const toml::node*, std::string>> out;
  if (const toml::array* a = n.as_array()) {
    if (a->empty()) fail(key + " is an empty array; give at least one value", &n);
    for (std::size_t k = 0; k < a->size(); ++k) {
      out.emplace_back(a->get(k), key + "[" + std::to_string(k) + "]");
    }
  } else {
    out.emplace_back(&n, key);
  }
  return out;
}

double alpha_value(const toml::node& n, const std::string& key) {
  const double a = number_value(n, key);
  if (!(a > 0 && a <= 1)) {
    fail(key + " = " + io::format_shortest(a) + " is out of range: must be in (0, 1]", &n);
  }
  return a;
}

double density_value(const toml::node& n, const std::string& key) {
  const double d = number_value(n, key);
  if (!(d > 0 && d <= io::kMaxDensity)) {
    fail(key + " = " + io::format_shortest(d) + " is out of range: must be in (0, " +
             io::format_shortest(io::kMaxDensity) + "]",
         &n);
  }
  return d;
}

std::int64_t particles_value(const toml::node& n, const std::string& key) {
  const std::int64_t v = integer_value(n, key);
  if (v <= 0 || v > 2147483647) {
    fail(key + " = " + std::to_string(v) + " is out of range: must be in 1 .. 2147483647", &n);
  }
  return v;
}

std::vector<std::int64_t> seeds_value(const toml::node& n, const std::string& key) {
  std::vector<std::int64_t> out;
  if (const toml::array* a = n.as_array()) {
    if (a->empty()) fail(key + " is an empty array; give replica numbers, e.g. [1, 2, 3]", &n);
    for (std::size_t k = 0; k < a->size(); ++k) {
      const std::string kk = key + "[" + std::to_string(k) + "]";
      const std::int64_t r = integer_value(*a->get(k), kk);
      if (r < 0) fail(kk + " = " + std::to_string(r) + " must be >= 0", a->get(k));
      if (std::find(out.begin(), out.end(), r) != out.end()) {
        fail(kk + " = " + std::to_string(r) + " repeats an earlier replica number", a->get(k));
      }
      out.push_back(r);
    }
    return out;
  }
  const std::int64_t count = integer_value(n, key);
  if (count < 1 || count > 100000) {
    fail(key + " = " + std::to_string(count) +
             " is out of range: give a number of replicas in 1 .. 100000, or an array of replica "
             "numbers",
         &n);
  }
  for (std::int64_t r = 1; r <= count; ++r) out.push_back(r);
  return out;
}
}  // namespace granshear::apps::sweep
