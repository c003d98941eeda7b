#pragma once
// The hard-disk engines (d = 2), EventEngine<Rule, SmoothDisks>, behind a compiled wall, as the
// rough-sphere engines are (engine/rough_engine.hpp says why): their code is generated once, in
// disk_engine.cpp, so that the 3-D smooth engines of the run driver and the benchmark compile
// exactly as without them. The interface is the part of EventEngine that the driver uses.
#include <csignal>
#include <cstdint>
#include <memory>

#include "engine/event_engine.hpp"
#include "rules/grain_model.hpp"

namespace granshear {

template <class Rule>
class DiskEngine {
 public:
  using Engine = EventEngine<Rule, SmoothDisks>;
  using Id = std::int32_t;

  DiskEngine(const SystemState& s, const Rule& rule, const SmoothDisks& model,
             const EngineOptions& opt = {});
  DiskEngine(const EngineImage& img, const Rule& rule, const SmoothDisks& model,
             const EngineOptions& opt = {});
  DiskEngine(DiskEngine&&) noexcept;
  DiskEngine& operator=(DiskEngine&&) noexcept;
  ~DiskEngine();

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
  const SmoothDisks& model() const;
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
