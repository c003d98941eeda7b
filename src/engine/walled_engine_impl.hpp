#pragma once
// The definitions of WalledEngine (walled_engine.hpp), included only by the units that
// instantiate it for one grain model: each member forwards to the engine.
#include "engine/walled_engine.hpp"
#include "rules/registry.hpp"

namespace granshear {

template <class Rule, class Model, bool Shells>
WalledEngine<Rule, Model, Shells>::WalledEngine(const SystemState& s, const Rule& rule,
                                                const Model& model, const EngineOptions& opt)
    : e_(std::make_unique<Engine>(s, rule, model, opt)) {}
template <class Rule, class Model, bool Shells>
WalledEngine<Rule, Model, Shells>::WalledEngine(const EngineImage& img, const Rule& rule,
                                                const Model& model, const EngineOptions& opt)
    : e_(std::make_unique<Engine>(img, rule, model, opt)) {}
template <class Rule, class Model, bool Shells>
WalledEngine<Rule, Model, Shells>::WalledEngine(WalledEngine&&) noexcept = default;
template <class Rule, class Model, bool Shells>
WalledEngine<Rule, Model, Shells>& WalledEngine<Rule, Model, Shells>::operator=(
    WalledEngine&&) noexcept = default;
template <class Rule, class Model, bool Shells>
WalledEngine<Rule, Model, Shells>::~WalledEngine() = default;

template <class Rule, class Model, bool Shells>
StopReason WalledEngine<Rule, Model, Shells>::run(std::uint64_t collision_target,
                                                  double time_target,
                                                  const volatile std::sig_atomic_t* stop) {
  return e_->run(collision_target, time_target, stop);
}
template <class Rule, class Model, bool Shells>
double WalledEngine<Rule, Model, Shells>::time() const {
  return e_->time();
}
template <class Rule, class Model, bool Shells>
std::uint64_t WalledEngine<Rule, Model, Shells>::collisions() const {
  return e_->collisions();
}
template <class Rule, class Model, bool Shells>
std::size_t WalledEngine<Rule, Model, Shells>::size() const {
  return e_->size();
}
template <class Rule, class Model, bool Shells>
double WalledEngine<Rule, Model, Shells>::box() const {
  return e_->box();
}
template <class Rule, class Model, bool Shells>
double WalledEngine<Rule, Model, Shells>::shear_rate() const {
  return e_->shear_rate();
}
template <class Rule, class Model, bool Shells>
const EngineStats& WalledEngine<Rule, Model, Shells>::stats() const {
  return e_->stats();
}
template <class Rule, class Model, bool Shells>
std::uint32_t WalledEngine<Rule, Model, Shells>::collision_count(Id i) const {
  return e_->collision_count(i);
}
template <class Rule, class Model, bool Shells>
const Rule& WalledEngine<Rule, Model, Shells>::rule() const {
  return e_->rule();
}
template <class Rule, class Model, bool Shells>
const Model& WalledEngine<Rule, Model, Shells>::model() const {
  return e_->model();
}
template <class Rule, class Model, bool Shells>
void WalledEngine<Rule, Model, Shells>::snapshot(Snapshot& out) const {
  e_->snapshot(out);
}
template <class Rule, class Model, bool Shells>
Snapshot WalledEngine<Rule, Model, Shells>::snapshot() const {
  return e_->snapshot();
}
template <class Rule, class Model, bool Shells>
SystemState WalledEngine<Rule, Model, Shells>::state() const {
  return e_->state();
}
template <class Rule, class Model, bool Shells>
EngineImage WalledEngine<Rule, Model, Shells>::image() const {
  return e_->image();
}
template <class Rule, class Model, bool Shells>
EngineImage WalledEngine<Rule, Model, Shells>::image(std::size_t begin, std::size_t end,
                                                     unsigned parts) const {
  return e_->image(begin, end, parts);
}
template <class Rule, class Model, bool Shells>
Accumulators WalledEngine<Rule, Model, Shells>::accumulators() const {
  return e_->accumulators();
}
template <class Rule, class Model, bool Shells>
double WalledEngine<Rule, Model, Shells>::bytes_per_particle() const {
  return e_->bytes_per_particle();
}
template <class Rule, class Model, bool Shells>
double WalledEngine<Rule, Model, Shells>::diameter(Id i) const {
  return e_->diameter(i);
}
template <class Rule, class Model, bool Shells>
double WalledEngine<Rule, Model, Shells>::mass(Id i) const {
  return e_->mass(i);
}

// The engines of one grain model for every collision rule of the registry (SHELLS: the
// neighbour-shell engines, true, or the cell engines, false).
#define GRANSHEAR_INSTANTIATE_WALLED_ENGINES_OF(MODEL, SHELLS)                         \
  static_assert(::granshear::Rules::size == 3,                                         \
                "instantiate WalledEngine for every rule of rules/registry.hpp");      \
  template class ::granshear::WalledEngine<::granshear::ConstantAlpha, MODEL, SHELLS>; \
  template class ::granshear::WalledEngine<::granshear::TCModel, MODEL, SHELLS>;       \
  template class ::granshear::WalledEngine<::granshear::VelocityDependentAlpha, MODEL, SHELLS>
#define GRANSHEAR_INSTANTIATE_WALLED_ENGINES(MODEL) \
  GRANSHEAR_INSTANTIATE_WALLED_ENGINES_OF(MODEL, false)

}  // namespace granshear
