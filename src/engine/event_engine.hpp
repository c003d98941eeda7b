#pragma once
// The event-driven engine: inelastic hard spheres in a Lees-Edwards cell.
//
// Design (see ../shared/ENGINE.md):
// - Delayed states: every sphere keeps its own local time; only spheres in an event are advanced.
// - One event per sphere in an O(1) calendar queue: the earlier of its best collision candidate
//   (partner + the partner's collision counter, invalidated lazily) and its cell exit.
// - Cells in sheared coordinates follow the flow, so streaming costs no cell crossings; the
//   Lees-Edwards images are plain periodic images of that grid. When the strain reaches 1/2 it
//   wraps to -1/2 (the same boundary, since the offset is only defined mod L): all spheres are
//   brought to the same time, time is rebased to zero, and the grid and predictions are rebuilt.
//   Without shear the same rebuild rebases time every `rebase_every_collisions` collisions, so
//   round-off does not grow with run length.
// - The loop is written once, templated on the collision rule (no virtual calls, no allocation).
//
// Every pair prediction and collision goes through the same kernels as the brute-force oracle
// (pair_prediction.hpp, collision.hpp), and predictions are pure functions of the two records, so
// the two engines produce the same collisions bit for bit; the tests rely on it.
#include <algorithm>
#include <array>
#include <csignal>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/lees_edwards.hpp"
#include "core/snapshot.hpp"
#include "engine/accumulators.hpp"
#include "engine/calendar_queue.hpp"
#include "engine/collision.hpp"
#include "engine/kinetic_integral.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/rebuild_schedule.hpp"
#include "engine/sheared_cell_grid.hpp"
#include "engine/system_state.hpp"

namespace granshear {

struct EngineOptions {
  double sigma = 1.0;                        // sphere diameter (the unit of length)
  std::uint64_t rebase_every_collisions = 0;  // 0: automatic (see rebuild_schedule.hpp)
  double events_per_bucket = 16;             // calendar-queue tuning
};

enum class StopReason { kCollisions, kTime, kSignal, kNoEvents };

// The per-sphere event record: the best collision candidate and the cell exit.
struct EventSlot {
  double t_coll = kNever;   // candidate collision time (local clock)
  double t_cross = kNever;  // cell exit time
  std::int32_t partner = -1;
  std::uint32_t partner_count = 0;  // partner's collision counter when predicted
  std::int32_t face = 0;            // exit face: 2 * axis + (side > 0)
  std::int32_t pad = 0;
};
static_assert(sizeof(EventSlot) == 32);

// Everything needed to continue a run exactly (the queue and grid are rebuilt from it).
struct EngineImage {
  std::vector<Particle> particles;
  std::vector<EventSlot> events;
  std::vector<std::array<std::int32_t, 3>> image;
  std::vector<double> last_collision;  // local clock
  LeesEdwards le;
  double t_now = 0, t_base = 0;
  Accumulators acc;  // without the free-flight tails of the spheres' current flights
  EngineStats stats;
  RebuildSchedule schedule;
  double sigma = 1;
};

template <class Rule>
class EventEngine {
 public:
  using Id = std::int32_t;

  EventEngine(const SystemState& s, const Rule& rule, const EngineOptions& opt = {})
      : rule_(rule), opt_(opt) {
    const std::size_t n = s.size();
    if (n < 2) throw std::invalid_argument("engine: need at least 2 particles");
    if (s.v.size() != n) throw std::invalid_argument("engine: positions and velocities differ in count");
    setup_geometry(s.L, s.shear_rate, s.strain, n);
    t_base_ = s.time;
    t_now_ = 0;
    acc_.collisions = s.collisions;
    p_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      p_[i].r = s.r[i];
      p_[i].v = s.v[i];
      p_[i].t = 0;
    }
    image_ = s.image.size() == n ? s.image : std::vector<std::array<std::int32_t, 3>>(n, {0, 0, 0});
    last_.assign(n, -kNever);
    if (s.last_collision.size() == n) {
      for (std::size_t i = 0; i < n; ++i) last_[i] = s.last_collision[i] - t_base_;
    }
    ev_.assign(n, EventSlot{});
    for (std::size_t i = 0; i < n; ++i) {
      wrap_into_cell(p_[i].r, p_[i].v, le_, le_.gamma0, &image_[i]);
    }
    schedule_ = RebuildSchedule::make(le_, acc_.collisions, n, opt_.rebase_every_collisions);
    rebuild_all();
  }

  EventEngine(const EngineImage& img, const Rule& rule, const EngineOptions& opt = {})
      : rule_(rule), opt_(opt) {
    opt_.sigma = img.sigma;
    const std::size_t n = img.particles.size();
    setup_geometry(img.le.L, img.le.shear_rate, img.le.gamma0, n);
    le_ = img.le;
    p_ = img.particles;
    ev_ = img.events;
    image_ = img.image;
    last_ = img.last_collision;
    t_now_ = img.t_now;
    t_base_ = img.t_base;
    acc_ = img.acc;
    stats_ = img.stats;
    schedule_ = img.schedule;
    for (std::size_t i = 0; i < n; ++i) grid_.insert(static_cast<Id>(i), p_[i].cell);
    reset_queue();
  }

  EngineImage image() const {
    return {p_, ev_, image_, last_, le_, t_now_, t_base_, acc_, stats_, schedule_, opt_.sigma};
  }

  // Process events until the collision count reaches `collision_target`, the absolute time
  // reaches `time_target` (the clock then stands exactly there), or *stop becomes non-zero.
  StopReason run(std::uint64_t collision_target, double time_target = kNever,
                 const volatile std::sig_atomic_t* stop = nullptr) {
    std::uint32_t poll = 0;
    for (;;) {
      if (acc_.collisions >= collision_target) return StopReason::kCollisions;
      if (stop != nullptr && (++poll & 1023u) == 0 && *stop != 0) return StopReason::kSignal;
      const Id i = queue_.top();
      const double te = i == CalendarQueue::kNone ? kNever : queue_.key(i);
      const double tw = schedule_.wrap_time;
      const double t_stop = time_target - t_base_;
      if (te == kNever && tw == kNever) return StopReason::kNoEvents;
      if (std::min(te, tw) > t_stop) {
        if (t_stop > t_now_) t_now_ = t_stop;
        return StopReason::kTime;
      }
      if (tw <= te) {
        rebuild_at(tw, true);
        continue;
      }
      queue_.pop();
      if (te > t_now_) t_now_ = te;
      ++stats_.events;
      process(i);
      if (acc_.collisions >= schedule_.rebase_at_collisions) rebuild_at(t_now_, false);
    }
  }

  // --- Observation (read-only: never changes the trajectory) ---
  double time() const { return t_base_ + t_now_; }
  std::uint64_t collisions() const { return acc_.collisions; }
  std::size_t size() const { return p_.size(); }
  double box() const { return le_.L; }
  double shear_rate() const { return le_.shear_rate; }
  double strain() const { return le_.strain(t_now_); }
  const EngineStats& stats() const { return stats_; }
  std::uint32_t collision_count(Id i) const { return p_[i].count; }
  const Rule& rule() const { return rule_; }
  const ShearedCellGrid& grid() const { return grid_; }

  // All spheres at the current time, in the primary cell.
  void snapshot(Snapshot& out) const {
    const std::size_t n = p_.size();
    out.L = le_.L;
    out.shear_rate = le_.shear_rate;
    out.offset = le_.offset_mod_L(t_now_);
    out.time = time();
    out.collisions = acc_.collisions;
    out.r.resize(n);
    out.v.resize(n);
    out.image.resize(n);
    const double gamma = le_.strain(t_now_);
    for (std::size_t i = 0; i < n; ++i) {
      out.r[i] = p_[i].position_at(t_now_);
      out.v[i] = p_[i].v;
      out.image[i] = image_[i];
      wrap_into_cell(out.r[i], out.v[i], le_, gamma, &out.image[i]);
    }
  }
  Snapshot snapshot() const {
    Snapshot s;
    snapshot(s);
    return s;
  }

  SystemState state() const {
    Snapshot s = snapshot();
    SystemState st;
    st.L = le_.L;
    st.shear_rate = le_.shear_rate;
    st.strain = le_.strain(t_now_);
    st.time = time();
    st.collisions = acc_.collisions;
    st.r = std::move(s.r);
    st.v = std::move(s.v);
    st.image = std::move(s.image);
    st.last_collision.resize(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) st.last_collision[i] = last_[i] + t_base_;
    return st;
  }

  // Running sums brought up to the current time (the open free flights included).
  Accumulators accumulators() const {
    Accumulators a = acc_;
    for (const Particle& p : p_) a.kinetic += kinetic_integral(p, t_now_ - p.t, le_.shear_rate);
    a.time = time();
    return a;
  }

  std::size_t bytes() const {
    return p_.capacity() * sizeof(Particle) + ev_.capacity() * sizeof(EventSlot) +
           image_.capacity() * sizeof(image_[0]) + last_.capacity() * sizeof(double) +
           grid_.bytes() +
           p_.size() * queue_.bytes_per_id() + queue_.bucket_count() * sizeof(Id);
  }
  double bytes_per_particle() const { return static_cast<double>(bytes()) / p_.size(); }

 private:
  void setup_geometry(double L, double shear_rate, double strain, std::size_t n) {
    if (!(L > 0)) throw std::invalid_argument("engine: box side must be positive");
    le_ = LeesEdwards{L, shear_rate, reduced_strain(strain)};
    inv_L_ = 1.0 / L;
    sigma2_ = opt_.sigma * opt_.sigma;
    // A static offset (a = 0, strain != 0) needs the sheared cell widths too.
    grid_.init(L, shear_rate != 0 || le_.gamma0 != 0, opt_.sigma, static_cast<Id>(n));
  }

  void process(Id i) {
    EventSlot& e = ev_[i];
    if (e.t_coll <= e.t_cross) {
      const Id j = e.partner;
      if (p_[j].count != e.partner_count) {
        ++stats_.stale;
        predict(i);
        schedule(i);
        return;
      }
      collide_pair(i, j, t_now_);
      predict(i);
      predict(j);
      schedule(i);
      schedule(j);
    } else {
      cross(i);
    }
  }

  void advance(Id i, double t) {
    Particle& p = p_[i];
    const double dt = t - p.t;
    if (dt != 0) {
      acc_.kinetic += kinetic_integral(p, dt, le_.shear_rate);
      p.r += p.v * dt;
    }
    p.t = t;
    wrap_into_cell(p.r, p.v, le_, le_.strain(t), &image_[i]);
  }

  void collide_pair(Id i, Id j, double t) {
    advance(i, t);
    advance(j, t);
    const CollisionOutcome out =
        collide(p_[i], p_[j], t, le_, inv_L_, rule_, t - last_[i], t - last_[j]);
    last_[i] = t;
    last_[j] = t;
    ++acc_.collisions;
    ++stats_.collisions;
    acc_.energy_loss += out.loss;
    acc_.virial += Sym3::outer(out.contact, out.impulse);
  }

  // Consider j as i's collision partner; ties go to the smaller id so the choice does not depend
  // on the order of the cell lists.
  void offer(Id i, Id j, double& best_t, Id& best_j) {
    const double t = predict_pair(p_[i], p_[j], le_, inv_L_, sigma2_);
    ++stats_.pair_tests;
    if (t < best_t || (t == best_t && t != kNever && j < best_j)) {
      best_t = t;
      best_j = j;
    }
  }

  // Full prediction for i: the 27 cells around it, and its cell exit.
  void predict(Id i) {
    double best_t = kNever;
    Id best_j = -1;
    grid_.for_each_near(p_[i].cell, [&](Id j) {
      if (j != i) offer(i, j, best_t, best_j);
    });
    set_candidate(i, best_t, best_j);
    set_exit(i);
  }

  void set_candidate(Id i, double t, Id j) {
    EventSlot& e = ev_[i];
    e.t_coll = t;
    e.partner = j;
    e.partner_count = j >= 0 ? p_[j].count : 0;
  }

  void set_exit(Id i) {
    const Particle& p = p_[i];
    const auto ex =
        grid_.exit(p.cell, p.position_at(t_now_), p.v, le_.strain(t_now_), le_.shear_rate);
    ev_[i].t_cross = t_now_ + ex.dt;
    ev_[i].face = ex.face;
  }

  void schedule(Id i) {
    const EventSlot& e = ev_[i];
    const double t = std::min(e.t_coll, e.t_cross);
    queue_.set(i, t > t_now_ ? t : t_now_);
  }

  void cross(Id i) {
    ++stats_.crossings;
    EventSlot& e = ev_[i];
    Particle& p = p_[i];
    const Id to = grid_.neighbour(p.cell, e.face);
    grid_.remove(i, p.cell);
    grid_.insert(i, to);
    p.cell = to;
    if (e.partner >= 0 && p_[e.partner].count != e.partner_count) {
      predict(i);  // the candidate is stale: nothing to build on
    } else {
      double best_t = e.t_coll;
      Id best_j = e.partner;
      grid_.for_each_entering(to, e.face, [&](Id j) { offer(i, j, best_t, best_j); });
      set_candidate(i, best_t, best_j);
      set_exit(i);
    }
    schedule(i);
  }

  // Bring every sphere to local time t, make t the new time origin, wrap the strain if it has
  // reached 1/2, and rebuild the grid, the predictions and the queue.
  void rebuild_at(double t, bool wrap) {
    ++stats_.rebuilds;
    const std::size_t n = p_.size();
    for (std::size_t i = 0; i < n; ++i) advance(static_cast<Id>(i), t);
    le_.gamma0 = RebuildSchedule::strain_after(le_, t, wrap);
    t_base_ += t;
    for (std::size_t i = 0; i < n; ++i) {
      p_[i].t = 0;
      last_[i] -= t;
    }
    t_now_ = 0;
    schedule_ = RebuildSchedule::make(le_, acc_.collisions, n, opt_.rebase_every_collisions);
    rebuild_all();
  }

  void rebuild_all() {
    const std::size_t n = p_.size();
    grid_.clear();
    const double gamma = le_.strain(t_now_);
    for (std::size_t i = 0; i < n; ++i) {
      p_[i].cell = grid_.cell_of(p_[i].position_at(t_now_), gamma);
      grid_.insert(static_cast<Id>(i), p_[i].cell);
    }
    for (std::size_t i = 0; i < n; ++i) predict(static_cast<Id>(i));
    reset_queue();
  }

  // Queue sized from the current predictions: buckets holding ~events_per_bucket events, a year
  // spanning several mean times to the next event.
  void reset_queue() {
    const std::size_t n = p_.size();
    double sum = 0;
    std::size_t finite = 0;
    for (const EventSlot& e : ev_) {
      const double t = std::min(e.t_coll, e.t_cross);
      if (t < kNever) {
        sum += std::max(0.0, t - t_now_);
        ++finite;
      }
    }
    const double mean = finite > 0 && sum > 0 ? sum / finite : 1.0;
    const double width = opt_.events_per_bucket * mean / static_cast<double>(n);
    const double year = 6.0 * mean;
    const Id buckets = static_cast<Id>(std::clamp(year / width, 16.0, 4.0 * n + 16));
    queue_.reset(static_cast<Id>(n), t_now_, width, buckets);
    for (std::size_t i = 0; i < n; ++i) schedule(static_cast<Id>(i));
  }

  Rule rule_;
  EngineOptions opt_;
  LeesEdwards le_;
  double inv_L_ = 1, sigma2_ = 1;
  double t_now_ = 0, t_base_ = 0;
  std::vector<Particle> p_;
  std::vector<EventSlot> ev_;
  std::vector<std::array<std::int32_t, 3>> image_;
  std::vector<double> last_;
  ShearedCellGrid grid_;
  CalendarQueue queue_;
  Accumulators acc_;
  EngineStats stats_;
  RebuildSchedule schedule_;
};

}  // namespace granshear
