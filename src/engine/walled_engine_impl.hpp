#pragma once
// The definitions of WalledEngine (walled_engine.hpp), included only by the units that
// instantiate it for one grain model: each member forwards to the engine.
#include "engine/walled_engine.hpp"
#include "rules/registry.hpp"

namespace granshear {

template <class Rule, class Model>
WalledEngine<Rule, Model>::WalledEngine(const SystemState& s, const Rule& rule, const Model& model,
                                        const EngineOptions& opt)
    : e_(std::make_unique<Engine>(s, rule, model, opt)) {}
template <class Rule, class Model>
WalledEngine<Rule, Model>::WalledEngine(const EngineImage& img, const Rule& rule,
                                        const Model& model, const EngineOptions& opt)
    : e_(std::make_unique<Engine>(img, rule, model, opt)) {}
template <class Rule, class Model>
WalledEngine<Rule, Model>::WalledEngine(WalledEngine&&) noexcept = default;
template <class Rule, class Model>
WalledEngine<Rule, Model>& WalledEngine<Rule, Model>::operator=(WalledEngine&&) noexcept = default;
template <class Rule, class Model>
WalledEngine<Rule, Model>::~WalledEngine() = default;

template <class Rule, class Model>
StopReason WalledEngine<Rule, Model>::run(std::uint64_t collision_target, double time_target,
                                          const volatile std::sig_atomic_t* stop) {
  return e_->run(collision_target, time_target, stop);
}
template <class Rule, class Model>
double WalledEngine<Rule, Model>::time() const {
  return e_->time();
}
template <class Rule, class Model>
std::uint64_t WalledEngine<Rule, Model>::collisions() const {
  return e_->collisions();
}
template <class Rule, class Model>
std::size_t WalledEngine<Rule, Model>::size() const {
  return e_->size();
}
template <class Rule, class Model>
double WalledEngine<Rule, Model>::box() const {
  return e_->box();
}
template <class Rule, class Model>
double WalledEngine<Rule, Model>::shear_rate() const {
  return e_->shear_rate();
}
template <class Rule, class Model>
const EngineStats& WalledEngine<Rule, Model>::stats() const {
  return e_->stats();
}
template <class Rule, class Model>
std::uint32_t WalledEngine<Rule, Model>::collision_count(Id i) const {
  return e_->collision_count(i);
}
template <class Rule, class Model>
const Rule& WalledEngine<Rule, Model>::rule() const {
  return e_->rule();
}
template <class Rule, class Model>
const Model& WalledEngine<Rule, Model>::model() const {
  return e_->model();
}
template <class Rule, class Model>
void WalledEngine<Rule, Model>::snapshot(Snapshot& out) const {
  e_->snapshot(out);
}
template <class Rule, class Model>
Snapshot WalledEngine<Rule, Model>::snapshot() const {
  return e_->snapshot();
}
template <class Rule, class Model>
SystemState WalledEngine<Rule, Model>::state() const {
  return e_->state();
}
template <class Rule, class Model>
EngineImage WalledEngine<Rule, Model>::image() const {
  return e_->image();
}
template <class Rule, class Model>
EngineImage WalledEngine<Rule, Model>::image(std::size_t begin, std::size_t end,
                                             unsigned parts) const {
  return e_->image(begin, end, parts);
}
template <class Rule, class Model>
Accumulators WalledEngine<Rule, Model>::accumulators() const {
  return e_->accumulators();
}
template <class Rule, class Model>
double WalledEngine<Rule, Model>::bytes_per_particle() const {
  return e_->bytes_per_particle();
}
template <class Rule, class Model>
double WalledEngine<Rule, Model>::diameter(Id i) const {
  return e_->diameter(i);
}
template <class Rule, class Model>
double WalledEngine<Rule, Model>::mass(Id i) const {
  return e_->mass(i);
}

// The engines of one grain model for every collision rule of the registry.
#define GRANSHEAR_INSTANTIATE_WALLED_ENGINES(MODEL)                               \
  static_assert(::granshear::Rules::size == 3,                                    \
                "instantiate WalledEngine for every rule of rules/registry.hpp"); \
  template class ::granshear::WalledEngine<::granshear::ConstantAlpha, MODEL>;    \
  template class ::granshear::WalledEngine<::granshear::TCModel, MODEL>;          \
  template class ::granshear::WalledEngine<::granshear::VelocityDependentAlpha, MODEL>

}  // namespace granshear
