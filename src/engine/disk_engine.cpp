// The hard-disk engines, compiled once (disk_engine.hpp says why).
#include "engine/disk_engine.hpp"

#include "rules/registry.hpp"

namespace granshear {

template <class Rule>
DiskEngine<Rule>::DiskEngine(const SystemState& s, const Rule& rule, const SmoothDisks& model,
                             const EngineOptions& opt)
    : e_(std::make_unique<Engine>(s, rule, model, opt)) {}
template <class Rule>
DiskEngine<Rule>::DiskEngine(const EngineImage& img, const Rule& rule, const SmoothDisks& model,
                             const EngineOptions& opt)
    : e_(std::make_unique<Engine>(img, rule, model, opt)) {}
template <class Rule>
DiskEngine<Rule>::DiskEngine(DiskEngine&&) noexcept = default;
template <class Rule>
DiskEngine<Rule>& DiskEngine<Rule>::operator=(DiskEngine&&) noexcept = default;
template <class Rule>
DiskEngine<Rule>::~DiskEngine() = default;

template <class Rule>
StopReason DiskEngine<Rule>::run(std::uint64_t collision_target, double time_target,
                                 const volatile std::sig_atomic_t* stop) {
  return e_->run(collision_target, time_target, stop);
}
template <class Rule>
double DiskEngine<Rule>::time() const {
  return e_->time();
}
template <class Rule>
std::uint64_t DiskEngine<Rule>::collisions() const {
  return e_->collisions();
}
template <class Rule>
std::size_t DiskEngine<Rule>::size() const {
  return e_->size();
}
template <class Rule>
double DiskEngine<Rule>::box() const {
  return e_->box();
}
template <class Rule>
double DiskEngine<Rule>::shear_rate() const {
  return e_->shear_rate();
}
template <class Rule>
const EngineStats& DiskEngine<Rule>::stats() const {
  return e_->stats();
}
template <class Rule>
std::uint32_t DiskEngine<Rule>::collision_count(Id i) const {
  return e_->collision_count(i);
}
template <class Rule>
const Rule& DiskEngine<Rule>::rule() const {
  return e_->rule();
}
template <class Rule>
const SmoothDisks& DiskEngine<Rule>::model() const {
  return e_->model();
}
template <class Rule>
void DiskEngine<Rule>::snapshot(Snapshot& out) const {
  e_->snapshot(out);
}
template <class Rule>
Snapshot DiskEngine<Rule>::snapshot() const {
  return e_->snapshot();
}
template <class Rule>
SystemState DiskEngine<Rule>::state() const {
  return e_->state();
}
template <class Rule>
EngineImage DiskEngine<Rule>::image() const {
  return e_->image();
}
template <class Rule>
EngineImage DiskEngine<Rule>::image(std::size_t begin, std::size_t end, unsigned parts) const {
  return e_->image(begin, end, parts);
}
template <class Rule>
Accumulators DiskEngine<Rule>::accumulators() const {
  return e_->accumulators();
}

template <class Rule>
double DiskEngine<Rule>::bytes_per_particle() const {
  return e_->bytes_per_particle();
}

// One for every collision rule of the registry.
static_assert(Rules::size == 3, "instantiate DiskEngine for every rule of rules/registry.hpp");
template class DiskEngine<ConstantAlpha>;
template class DiskEngine<TCModel>;
template class DiskEngine<VelocityDependentAlpha>;

}  // namespace granshear
