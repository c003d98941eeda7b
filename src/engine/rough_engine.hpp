#pragma once
// The rough-sphere engines, EventEngine<Rule, RoughSpheres>, behind a compiled wall: their code is
// generated once, in rough_engine.cpp, and a translation unit that holds engines of both models
// (the run driver, the benchmark) only calls it. Instantiated there beside the smooth engines,
// the rough ones would share GCC's inlining budget of that unit and change how the smooth
// engines' event loops are inlined (measured: 3-6 % slower smooth runs, from helpers that were
// no longer inlined); behind the wall the smooth engines compile exactly as without them.
// The interface is the part of EventEngine that the driver uses.
#include <csignal>
#include <cstdint>
#include <memory>

#include "engine/event_engine.hpp"
#include "rules/grain_model.hpp"

namespace granshear {

template <class Rule>
class RoughEngine {
 public:
  using Engine = EventEngine<Rule, RoughSpheres>;
  using Id = std::int32_t;

  RoughEngine(const SystemState& s, const Rule& rule, const RoughSpheres& model,
              const EngineOptions& opt = {});
  RoughEngine(const EngineImage& img, const Rule& rule, const RoughSpheres& model,
              const EngineOptions& opt = {});
  RoughEngine(RoughEngine&&) noexcept;
  RoughEngine& operator=(RoughEngine&&) noexcept;
  ~RoughEngine();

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
  const RoughSpheres& model() const;
  void snapshot(Snapshot& out) const;
  Snapshot snapshot() const;
  SystemState state() const;
  EngineImage image() const;
  EngineImage image(std::size_t begin, std::size_t end, unsigned parts) const;
  Accumulators accumulators() const;
  double bytes_per_particle() const;

 private:
  std::unique_ptr<Engine> e_;
};

}  // namespace granshear
