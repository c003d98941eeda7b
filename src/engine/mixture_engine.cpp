// The mixture engines, compiled once (mixture_engine.hpp says why).
#include "engine/mixture_engine.hpp"

#include "rules/registry.hpp"

namespace granshear {

template <class Rule>
MixtureEngine<Rule>::MixtureEngine(const SystemState& s, const Rule& rule, const Mixture& model,
                                   const EngineOptions& opt)
    : e_(std::make_unique<Engine>(s, rule, model, opt)) {}
template <class Rule>
MixtureEngine<Rule>::MixtureEngine(const EngineImage& img, const Rule& rule, const Mixture& model,
                                   const EngineOptions& opt)
    : e_(std::make_unique<Engine>(img, rule, model, opt)) {}
template <class Rule>
MixtureEngine<Rule>::MixtureEngine(MixtureEngine&&) noexcept = default;
template <class Rule>
MixtureEngine<Rule>& MixtureEngine<Rule>::operator=(MixtureEngine&&) noexcept = default;
template <class Rule>
MixtureEngine<Rule>::~MixtureEngine() = default;

template <class Rule>
StopReason MixtureEngine<Rule>::run(std::uint64_t collision_target, double time_target,
                                    const volatile std::sig_atomic_t* stop) {
  return e_->run(collision_target, time_target, stop);
}
template <class Rule>
double MixtureEngine<Rule>::time() const {
  return e_->time();
}
template <class Rule>
std::uint64_t MixtureEngine<Rule>::collisions() const {
  return e_->collisions();
}
template <class Rule>
std::size_t MixtureEngine<Rule>::size() const {
  return e_->size();
}
template <class Rule>
double MixtureEngine<Rule>::box() const {
  return e_->box();
}
template <class Rule>
double MixtureEngine<Rule>::shear_rate() const {
  return e_->shear_rate();
}
template <class Rule>
const EngineStats& MixtureEngine<Rule>::stats() const {
  return e_->stats();
}
template <class Rule>
std::uint32_t MixtureEngine<Rule>::collision_count(Id i) const {
  return e_->collision_count(i);
}
template <class Rule>
const Rule& MixtureEngine<Rule>::rule() const {
  return e_->rule();
}
template <class Rule>
const Mixture& MixtureEngine<Rule>::model() const {
  return e_->model();
}
template <class Rule>
void MixtureEngine<Rule>::snapshot(Snapshot& out) const {
  e_->snapshot(out);
}
template <class Rule>
Snapshot MixtureEngine<Rule>::snapshot() const {
  return e_->snapshot();
}
template <class Rule>
SystemState MixtureEngine<Rule>::state() const {
  return e_->state();
}
template <class Rule>
EngineImage MixtureEngine<Rule>::image() const {
  return e_->image();
}
template <class Rule>
Accumulators MixtureEngine<Rule>::accumulators() const {
  return e_->accumulators();
}

template <class Rule>
double MixtureEngine<Rule>::bytes_per_particle() const {
  return e_->bytes_per_particle();
}

template <class Rule>
double MixtureEngine<Rule>::diameter(Id i) const {
  return e_->diameter(i);
}
template <class Rule>
double MixtureEngine<Rule>::mass(Id i) const {
  return e_->mass(i);
}

// One for every collision rule of the registry.
static_assert(Rules::size == 3, "instantiate MixtureEngine for every rule of rules/registry.hpp");
template class MixtureEngine<ConstantAlpha>;
template class MixtureEngine<TCModel>;
template class MixtureEngine<VelocityDependentAlpha>;

}  // namespace granshear
