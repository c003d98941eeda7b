#pragma once
// One parameter of a collision rule as the configuration sees it: the stage key, the rule's
// member that holds it, the interval of allowed values and what it means. A rule lists its
// parameters in `static constexpr auto parameters()`; the configuration reader, the effective
// config.toml and the checkpoint all go through that list (rules/registry.hpp).
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

namespace granshear {

template <class Rule>
struct RuleParameter {
  std::string_view key;  // stage key, e.g. "v_ref"
  double Rule::*member;
  double lo = -std::numeric_limits<double>::infinity();  // allowed: lo < x (or <=), x < hi (or <=)
  bool lo_open = true;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = true;
  std::string_view meaning = {};

  constexpr bool allows(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  // "must be in (0, 1]", "must be > 0", "must be >= 0".
  std::string allowed() const {
    auto num = [](double x) {
      std::string s = std::to_string(x);
      s.erase(s.find_last_not_of('0') + 1);
      if (!s.empty() && s.back() == '.') s.pop_back();
      return s;
    };
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi) {
      return std::string("must be in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
             (hi_open ? ")" : "]");
    }
    if (has_lo) return std::string("must be ") + (lo_open ? "> " : ">= ") + num(lo);
    if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + num(hi);
    return "must be a finite number";
  }
};

}  // namespace granshear
