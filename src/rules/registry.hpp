#pragma once
// The collision rules, in one list. Everything that needs to know which rules exist goes
// through it: the configuration reader (a stage's `rule` and its parameters), the effective
// config.toml, the run driver (one engine type per rule, generated from the list) and the
// checkpoint (the rule by name and its parameter values).
//
// A rule is a plain struct with
//   double restitution(const Contact&) const;         // the coefficient for one contact
//   static constexpr std::string_view name;           // its value of the stage key `rule`
//   static constexpr auto parameters();               // std::array<RuleParameter<Rule>, K>
//   static constexpr bool constant_restitution;       // one alpha for every collision (the
//                                                     // theory's energy balance applies)
//   friend bool operator==(const Rule&, const Rule&) = default;
// and optionally a check across its parameters,
//   std::optional<std::pair<std::string_view, std::string>> problem() const;  // key, allowed
// Adding a rule: write its header in src/rules/ and add it to `Rules` below (and document it in
// docs/configuration.md).
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "rules/constant_alpha.hpp"
#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"

namespace granshear {

template <class... R>
struct RuleList {
  static constexpr std::size_t size = sizeof...(R);
  // A rule of any of the kinds (what a stage runs).
  using Any = std::variant<R...>;
  // Engine<R>... as one variant, e.g. std::variant<EventEngine<ConstantAlpha>, ...>.
  template <template <class> class Engine>
  using Apply = std::variant<Engine<R>...>;
  // Two engine families as one variant (e.g. smooth and rough spheres for every rule).
  template <template <class> class E1, template <class> class E2>
  using Apply2 = std::variant<E1<R>..., E2<R>...>;
  // Three (smooth spheres, rough spheres and hard disks).
  template <template <class> class E1, template <class> class E2, template <class> class E3>
  using Apply3 = std::variant<E1<R>..., E2<R>..., E3<R>...>;

  static constexpr std::array<std::string_view, size> names() { return {R::name...}; }

  // f(std::type_identity<R>{}) for every rule type R, in the order of the list.
  template <class F>
  static void for_each(F&& f) {
    (f(std::type_identity<R>{}), ...);
  }

  // The rule called `name` with its default parameters, if there is one.
  static std::optional<Any> make(std::string_view name) {
    std::optional<Any> out;
    ((R::name == name && !out ? (out.emplace(std::in_place_type<R>), true) : false), ...);
    return out;
  }
};

using Rules = RuleList<ConstantAlpha, TCModel, VelocityDependentAlpha>;
using AnyRule = Rules::Any;

inline std::string_view rule_name(const AnyRule& r) {
  return std::visit([](const auto& x) -> std::string_view { return x.name; }, r);
}

// The parameter values of a rule in the order of its parameters().
template <class Rule>
std::vector<double> rule_values(const Rule& r) {
  std::vector<double> v;
  for (const auto& p : Rule::parameters()) v.push_back(r.*p.member);
  return v;
}
inline std::vector<double> rule_values(const AnyRule& r) {
  return std::visit([](const auto& x) { return rule_values(x); }, r);
}

// The rule called `name` with these values (as from rule_values); nullopt if there is no such
// rule or the number of values is not its number of parameters.
inline std::optional<AnyRule> rule_from_values(std::string_view name,
                                               std::span<const double> values) {
  std::optional<AnyRule> r = Rules::make(name);
  if (!r) return r;
  const bool ok = std::visit(
      [&](auto& x) {
        const auto ps = std::decay_t<decltype(x)>::parameters();
        if (ps.size() != values.size()) return false;
        for (std::size_t k = 0; k < ps.size(); ++k) x.*ps[k].member = values[k];
        return true;
      },
      *r);
  if (!ok) r.reset();
  return r;
}

}  // namespace granshear
