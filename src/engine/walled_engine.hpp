#pragma once
// An engine of a grain model other than smooth spheres, EventEngine<Rule, Model>, behind a
// compiled wall: its code is generated once, in the model's own unit (rough_engine.cpp,
// disk_engine.cpp, mixture_engine.cpp, which include walled_engine_impl.hpp and instantiate it
// for every rule), and a translation unit that holds engines of several models (the run driver,
// the benchmark) only calls it. Instantiated there beside the smooth engines, these engines
// would share GCC's inlining budget of that unit and change how the smooth engines' event loops
// are inlined (measured with the rough engines: 3-6 % slower smooth runs, from helpers that
// were no longer inlined); behind the wall the smooth engines compile exactly as without them.
// The interface is the part of EventEngine that the driver uses.
#include <csignal>
#include <cstdint>
#include <memory>

#include "engine/event_engine.hpp"
#include "rules/grain_model.hpp"

namespace granshear {

// Shells: the neighbour-shell engine EventEngine<Rule, Model, true> (shell_engine.hpp).
template <class Rule, class Model, bool Shells = false>
class WalledEngine {
 public:
  using Engine = EventEngine<Rule, Model, Shells>;
  using Id = std::int32_t;

  WalledEngine(const SystemState& s, const Rule& rule, const Model& model,
               const EngineOptions& opt = {});
  WalledEngine(const EngineImage& img, const Rule& rule, const Model& model,
               const EngineOptions& opt = {});
  WalledEngine(WalledEngine&&) noexcept;
  WalledEngine& operator=(WalledEngine&&) noexcept;
  ~WalledEngine();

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
  const Model& model() const;
  void snapshot(Snapshot& out) const;
  Snapshot snapshot() const;
  SystemState state() const;
  EngineImage image() const;
  EngineImage image(std::size_t begin, std::size_t end, unsigned parts) const;
  Accumulators accumulators() const;
  double bytes_per_particle() const;
  double diameter(Id i) const;  // present diameter of grain i (original id); sigma if identical
  double mass(Id i) const;      // its mass; 1 if identical

 private:
  std::unique_ptr<Engine> e_;
};

}  // namespace granshear
