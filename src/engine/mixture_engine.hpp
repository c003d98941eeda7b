#pragma once
// The mixture engines, EventEngine<Rule, Mixture>, behind a compiled wall: their code is
// generated once, in mixture_engine.cpp, and a translation unit that holds engines of both models
// (the run driver, the benchmark) only calls it. Instantiated there beside the smooth engines,
// the mixture ones would share GCC's inlining budget of that unit and change how the smooth
// engines' event loops are inlined (as measured for the rough engines, rough_engine.hpp);
// behind the wall the smooth engines compile exactly as without them.
// The interface is the part of EventEngine that the driver uses.
#include <csignal>
#include <cstdint>
#include <memory>

#include "engine/event_engine.hpp"
#include "rules/grain_model.hpp"

namespace granshear {

template <class Rule>
class MixtureEngine {
 public:
  using Engine = EventEngine<Rule, Mixture>;
  using Id = std::int32_t;

  MixtureEngine(const SystemState& s, const Rule& rule, const Mixture& model,
                const EngineOptions& opt = {});
  MixtureEngine(const EngineImage& img, const Rule& rule, const Mixture& model,
                const EngineOptions& opt = {});
  MixtureEngine(MixtureEngine&&) noexcept;
  MixtureEngine& operator=(MixtureEngine&&) noexcept;
  ~MixtureEngine();

  StopReason run(std::uint64_t collision_target, double time_target = kNever,
                 const volatile std::sig_atomic_t* stop = nullptr);
  double time() const;
  std::uint64_t collisions() const;
  std::size_t size() const;
  double box() const;
  double shear_rate() const;
  const EngineStats& stats() const;
  std::uint32_t collision_count(Id i) const;
  const Rule& rule() const;
  const Mixture& model() const;
  void snapshot(Snapshot& out) const;
  Snapshot snapshot() const;
  SystemState state() const;
  EngineImage image() const;
  Accumulators accumulators() const;
  double bytes_per_particle() const;
  double diameter(Id i) const;  // present diameter of sphere i (original id)
  double mass(Id i) const;

 private:
  std::unique_ptr<Engine> e_;
};

}  // namespace granshear
