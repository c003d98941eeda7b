#pragma once
// The reference engine: slow and obviously correct. Every step it predicts every pair (no cells,
// no lists, no queue, no invalidation), takes the earliest collision, and performs it. It shares
// only the kinematic kernels (pair prediction, collision, advance, rebuild schedule) with the fast
// engine, so the two must produce the same collisions bit for bit. For tests only: O(N^2) per event.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/lees_edwards.hpp"
#include "engine/collision.hpp"
#include "engine/event_engine.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/rebuild_schedule.hpp"
#include "engine/system_state.hpp"

namespace granshear {

struct CollisionRecord {
  std::int32_t i, j;  // i < j
  double time;        // absolute
  friend bool operator==(const CollisionRecord&, const CollisionRecord&) = default;
};

template <class Rule>
class BruteForceEngine {
 public:
  BruteForceEngine(const SystemState& s, const Rule& rule, const EngineOptions& opt = {})
      : rule_(rule), opt_(opt) {
    const std::size_t n = s.size();
    le_ = LeesEdwards{s.L, s.shear_rate, reduced_strain(s.strain)};
    inv_L_ = 1.0 / s.L;
    sigma2_ = opt.sigma * opt.sigma;
    t_base_ = s.time;
    collisions_ = s.collisions;
    p_.resize(n);
    last_.assign(n, -kNever);
    for (std::size_t i = 0; i < n; ++i) {
      p_[i].r = s.r[i];
      p_[i].v = s.v[i];
      wrap_into_cell(p_[i].r, p_[i].v, le_, le_.gamma0);
      if (s.last_collision.size() == n) last_[i] = s.last_collision[i] - t_base_;
    }
    schedule_ = RebuildSchedule::make(le_, collisions_, n, opt_.rebase_every_collisions);
  }

  // Advance to the next collision and perform it; false if no collision will ever happen.
  bool next_collision(CollisionRecord& rec) {
    const std::int32_t n = static_cast<std::int32_t>(p_.size());
    for (;;) {
      double best = kNever;
      std::int32_t bi = -1, bj = -1;
      for (std::int32_t i = 0; i < n; ++i) {
        for (std::int32_t j = i + 1; j < n; ++j) {
          const double t = predict_pair(p_[i], p_[j], le_, inv_L_, sigma2_);
          if (t < best) {  // strict: ties keep the lexicographically first pair
            best = t;
            bi = i;
            bj = j;
          }
        }
      }
      const double tw = schedule_.wrap_time;
      if (best == kNever && tw == kNever) return false;
      if (tw <= best) {
        rebuild_at(tw, true);
        continue;
      }
      if (best > t_now_) t_now_ = best;
      advance(bi, t_now_);
      advance(bj, t_now_);
      const CollisionOutcome out = collide(p_[bi], p_[bj], t_now_, le_, inv_L_, rule_,
                                           t_now_ - last_[bi], t_now_ - last_[bj]);
      last_[bi] = last_[bj] = t_now_;
      energy_loss_ += out.loss;
      ++collisions_;
      rec = {bi, bj, t_base_ + t_now_};
      if (collisions_ >= schedule_.rebase_at_collisions) rebuild_at(t_now_, false);
      return true;
    }
  }

  std::uint64_t collisions() const { return collisions_; }
  double time() const { return t_base_ + t_now_; }
  double energy_loss() const { return energy_loss_; }
  const std::vector<Particle>& particles() const { return p_; }

  // Velocities of all spheres at the current time, in the primary cell (as the fast engine's).
  std::vector<Vec3> velocities() const {
    std::vector<Vec3> v(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) {
      Vec3 r = p_[i].position_at(t_now_);
      v[i] = p_[i].v;
      wrap_into_cell(r, v[i], le_, le_.strain(t_now_));
    }
    return v;
  }

 private:
  void advance(std::int32_t i, double t) {
    Particle& p = p_[i];
    p.r += p.v * (t - p.t);
    p.t = t;
    wrap_into_cell(p.r, p.v, le_, le_.strain(t));
  }

  void rebuild_at(double t, bool wrap) {
    for (std::size_t i = 0; i < p_.size(); ++i) advance(static_cast<std::int32_t>(i), t);
    le_.gamma0 = RebuildSchedule::strain_after(le_, t, wrap);
    t_base_ += t;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_[i].t = 0;
      last_[i] -= t;
    }
    t_now_ = 0;
    schedule_ = RebuildSchedule::make(le_, collisions_, p_.size(), opt_.rebase_every_collisions);
  }

  Rule rule_;
  EngineOptions opt_;
  LeesEdwards le_;
  double inv_L_ = 1, sigma2_ = 1, t_now_ = 0, t_base_ = 0, energy_loss_ = 0;
  std::uint64_t collisions_ = 0;
  std::vector<Particle> p_;
  std::vector<double> last_;
  RebuildSchedule schedule_;
};

}  // namespace granshear
