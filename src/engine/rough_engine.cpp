// The rough-sphere engines, compiled once (rough_engine.hpp says why).
#include "engine/rough_engine.hpp"

#include "rules/registry.hpp"

namespace granshear {

template <class Rule>
RoughEngine<Rule>::RoughEngine(const SystemState& s, const Rule& rule, const RoughSpheres& model,
                               const EngineOptions& opt)
    : e_(std::make_unique<Engine>(s, rule, model, opt)) {}
template <class Rule>
RoughEngine<Rule>::RoughEngine(const EngineImage& img, const Rule& rule, const RoughSpheres& model,
                               const EngineOptions& opt)
    : e_(std::make_unique<Engine>(img, rule, model, opt)) {}
template <class Rule>
RoughEngine<Rule>::RoughEngine(RoughEngine&&) noexcept = default;
template <class Rule>
RoughEngine<Rule>& RoughEngine<Rule>::operator=(RoughEngine&&) noexcept = default;
template <class Rule>
RoughEngine<Rule>::~RoughEngine() = default;

template <class Rule>
StopReason RoughEngine<Rule>::run(std::uint64_t collision_target, double time_target,
                                  const volatile std::sig_atomic_t* stop) {
  return e_->run(collision_target, time_target, stop);
}
template <class Rule>
double RoughEngine<Rule>::time() const {
  return e_->time();
}
template <class Rule>
std::uint64_t RoughEngine<Rule>::collisions() const {
  return e_->collisions();
}
template <class Rule>
std::size_t RoughEngine<Rule>::size() const {
  return e_->size();
}
template <class Rule>
double RoughEngine<Rule>::box() const {
  return e_->box();
}
template <class Rule>
double RoughEngine<Rule>::shear_rate() const {
  return e_->shear_rate();
}
template <class Rule>
const EngineStats& RoughEngine<Rule>::stats() const {
  return e_->stats();
}
template <class Rule>
std::uint32_t RoughEngine<Rule>::collision_count(Id i) const {
  return e_->collision_count(i);
}
template <class Rule>
const Rule& RoughEngine<Rule>::rule() const {
  return e_->rule();
}
template <class Rule>
const RoughSpheres& RoughEngine<Rule>::model() const {
  return e_->model();
}
template <class Rule>
void RoughEngine<Rule>::snapshot(Snapshot& out) const {
  e_->snapshot(out);
}
template <class Rule>
Snapshot RoughEngine<Rule>::snapshot() const {
  return e_->snapshot();
}
template <class Rule>
SystemState RoughEngine<Rule>::state() const {
  return e_->state();
}
template <class Rule>
EngineImage RoughEngine<Rule>::image() const {
  return e_->image();
}
template <class Rule>
EngineImage RoughEngine<Rule>::image(std::size_t begin, std::size_t end, unsigned parts) const {
  return e_->image(begin, end, parts);
}
template <class Rule>
Accumulators RoughEngine<Rule>::accumulators() const {
  return e_->accumulators();
}

template <class Rule>
double RoughEngine<Rule>::bytes_per_particle() const {
  return e_->bytes_per_particle();
}

// One for every collision rule of the registry.
static_assert(Rules::size == 3, "instantiate RoughEngine for every rule of rules/registry.hpp");
template class RoughEngine<ConstantAlpha>;
template class RoughEngine<TCModel>;
template class RoughEngine<VelocityDependentAlpha>;

}  // namespace granshear
