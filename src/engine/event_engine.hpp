#pragma once
// The event-driven engine: inelastic hard spheres in a Lees-Edwards cell.
//
// Design (BENCHMARKS.md describes it with measurements):
// - Delayed states: every sphere keeps its own local time; only spheres in an event are advanced.
// - One event per sphere in an O(1) calendar queue: the earlier of its best collision candidate
//   (partner + the partner's collision counter, invalidated lazily) and its cell exit. Each
//   sphere also keeps its second-best candidate, so a stale best (the partner collided with
//   someone else first) usually costs no re-prediction at all.
// - Cells in sheared coordinates follow the flow, so streaming costs no cell crossings; the
//   Lees-Edwards images are plain periodic images of that grid. When the strain reaches 1/2 it
//   wraps to -1/2 (the same boundary, since the offset is only defined mod L): all spheres are
//   brought to the same time, time is rebased to zero, and the grid and predictions are rebuilt.
//   Without shear the same rebuild rebases time every `rebase_every_collisions` collisions, so
//   round-off does not grow with run length. A rebuild tests every neighbouring pair once (not
//   twice), and for large systems renumbers the spheres in cell order so that neighbours sit
//   near each other in memory.
// - Neighbourhood scans gather the member ids of a block of cells first and then run a
//   branch-free pair kernel over them (pair_kernel.hpp). After a collision the two spheres are
//   predicted together: one scan of the union of their neighbourhoods, each candidate loaded once.
// - The loop is written once, templated on the collision rule, on the grain model
//   (rules/grain_model.hpp: smooth or rough spheres) and on whether the box is sheared (no
//   virtual calls, no allocation). Rough spheres keep their angular velocities in an array of
//   their own that only a collision touches (spins are constant in free flight and do not change
//   a contact time); the smooth model has no such array and no branch for it. Mixtures keep
//   diameters and masses in arrays of their own and scan with a scalar per-pair kernel
//   (mixture_kernel.hpp), chosen at compile time: the identical-sphere loops are unchanged.
// - Hard disks (SmoothDisks, d = 2, docs/two-dimensions.md) are the smooth model with the
//   dimension 2 as a compile-time constant: positions and velocities keep their z lanes, exactly
//   0 (a contact normal has n_z = 0), and the cell grid has no z axis (ShearedCellGridD<2>).
// - Neighbour shells (EventEngine<Rule, Model, true>, neighbour_shells.hpp, docs/engine.md): for
//   dense fluids, predictions test per-sphere neighbour lists with a skin instead of the cell
//   blocks, and leaving a shell replaces the cell crossings; the grid then holds shell centres.
//   The default (false) compiles none of it (its trajectories are unchanged).
// - Pieces in their own headers: the per-sphere event records (event_record.hpp), the best-pair
//   tracker (best_pair.hpp) and the SSE2 first passes of the scans (simd_scan.hpp; the scalar
//   forms, selected by GRANSHEAR_NO_SIMD, give the same results bit for bit).
//
// Predictions are pure functions of the two records (pair_prediction.hpp; pair_kernel.hpp is a
// bit-identical form of it); every record is advanced at its sphere's collisions, cell crossings
// and rebuilds, so the minimum image at the later record time is the colliding one. The
// brute-force oracle (src/oracle) shares none of this code; the tests compare the two collision
// by collision.
//
// Numbering: internally spheres may be renumbered (EngineOptions::renumber); everything public
// (collision_count, snapshot, state, image) speaks the original ids. Only exact ties between
// simultaneous events could be resolved differently under another numbering.
#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/lees_edwards.hpp"
#include "core/snapshot.hpp"
#include "engine/accumulators.hpp"
#include "engine/best_pair.hpp"
#include "engine/calendar_queue.hpp"
#include "engine/collision.hpp"
#include "engine/event_record.hpp"
#include "engine/huge_page_allocator.hpp"
#include "engine/kinetic_integral.hpp"
#include "engine/mixture_kernel.hpp"
#include "engine/neighbour_shells.hpp"
#include "engine/pair_kernel.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/rebuild_schedule.hpp"
#include "engine/sheared_cell_grid.hpp"
#include "engine/simd.hpp"
#include "engine/simd_scan.hpp"
#include "engine/simd_scan_avx2.hpp"
#include "engine/system_state.hpp"
#include "rules/grain_model.hpp"

namespace granshear {

struct EngineOptions {
  double sigma = 1.0;                         // sphere diameter (the unit of length)
  std::uint64_t rebase_every_collisions = 0;  // 0: automatic (see rebuild_schedule.hpp)
  double events_per_bucket = 16;              // calendar-queue tuning
  // Renumber the spheres in cell order at every rebuild (memory locality for large N):
  // -1 automatic (N >= kRenumberAuto), 0 never, 1 always. Results do not depend on it (only
  // the resolution of exact ties between simultaneous events could).
  int renumber = -1;
  // Fetch ahead for the next events, a sum of: 1 the records of the likely event after next,
  // 2 the partner of the next collision, 4 the cells the next event will scan (the next event's
  // own record is always fetched). -1: automatic (3, measured best at N = 13500 and 256000).
  int prefetch = -1;
  // Neighbour shells (EventEngine<Rule, Model, true> only; docs/engine.md): the skin in sigma
  // (a shell is a ball of radius skin / 2 around a centre moving with the flow; lists hold the
  // spheres within sigma + skin), and under shear the strain a shell lives at most.
  double shell_skin = 0.5;
  double shell_strain_span = 1.0;
  // The scans' four-lane AVX2 forms (simd_scan_avx2.hpp) on a CPU that has AVX2: -1 automatic
  // (yes if it has), 0 never (two-lane SSE2 only). Results do not depend on it, bit for bit.
  int avx2 = -1;
  static constexpr std::size_t kRenumberAuto = 50000;
};

enum class StopReason { kCollisions, kTime, kSignal, kNoEvents };

// Everything needed to continue a run exactly (the queue and grid are rebuilt from it).
// All arrays are indexed by original sphere id; partner ids in `events` are original ids.
// `order` is the engine's internal numbering (order[k] = original id of internal sphere k;
// empty = identity), restored so that a continued run is bit for bit the run that never stopped.
struct EngineImage {
  std::vector<Particle> particles;
  std::vector<EventSlot> events;
  std::vector<std::array<std::int32_t, 3>> image;
  std::vector<double> last_collision;  // local clock
  std::vector<std::int32_t> order;
  LeesEdwards le;
  double t_now = 0, t_base = 0;
  Accumulators acc;  // without the free-flight tails of the spheres' current flights
  EngineStats stats;
  RebuildSchedule schedule;
  double sigma = 1;
  std::vector<Vec3> omega;  // angular velocities (rough spheres only; empty for smooth ones)
  // Mixtures only (empty otherwise): diameters at local time 0, masses, species labels, and
  // the growth rate relative to the diameters at local time 0.
  std::vector<double> diameter, mass;
  std::vector<std::int32_t> species;
  double growth = 0;
  // Neighbour shells only (EventEngine<Rule, Model, true>; empty for the cell engine, whose
  // images and checkpoints are as before): each shell's centre (sheared coordinates) and the
  // local time it was built, from which the engine rebuilds the windows and the lists with the
  // same content (the order of a list decides nothing: ties between candidates go to the smaller
  // id); the options the lists were built with; and a checksum of the lists (original ids, order
  // free), checked after the rebuild.
  std::vector<Vec3> shell_centre;
  std::vector<double> shell_built;
  double shell_skin = 0, shell_strain_span = 0;
  std::uint64_t shell_lists = 0;
};

// The per-grain arrays of an EngineImage, as bits (EventEngine::image(begin, end, parts)).
enum EngineImagePart : unsigned {
  kImageParticles = 1,
  kImageEvents = 2,
  kImageImage = 4,
  kImageLastCollision = 8,
  kImageOrder = 16,
  kImageOmega = 32,      // rough spheres only
  kImageSizes = 64,      // mixtures only: diameter, mass and species rows
  kImageShells = 128,    // neighbour shells only: shell_centre and shell_built rows
  kImageShellSum = 256,  // neighbour shells only: the lists' checksum (a pass over all lists)
};

// An engine image given in pieces (a checkpoint read from its file a piece at a time): `head`
// holds the scalars (and, for mixtures, the sizes), `piece(begin, end, parts)` the rows
// [begin, end) of the arrays named by `parts` as EventEngine::image(begin, end, parts) gives
// them (`order`: all n rows at once). Engines of other models than smooth spheres (behind
// walled_engine.hpp) take the whole image: whole() reads it, and the conversion lets the run
// driver hand either kind of engine the same thing.
struct EngineImagePieces {
  std::size_t n = 0;
  EngineImage head;
  bool has_order = false, has_omega = false;
  std::size_t rows = 16384;
  std::function<EngineImage(std::size_t begin, std::size_t end, unsigned parts)> piece;

  EngineImage whole() const {
    EngineImage img = head;
    unsigned parts = kImageParticles | kImageEvents | kImageImage | kImageLastCollision;
    if (has_order) parts |= kImageOrder;
    if (has_omega) parts |= kImageOmega;
    EngineImage all = piece(0, n, parts);
    img.particles = std::move(all.particles);
    img.events = std::move(all.events);
    img.image = std::move(all.image);
    img.last_collision = std::move(all.last_collision);
    img.order = std::move(all.order);
    img.omega = std::move(all.omega);
    return img;
  }
  operator EngineImage() const { return whole(); }  // NOLINT: see above
};

// Shells = true: the neighbour-shell engine for dense fluids (neighbour_shells.hpp): predictions
// test per-sphere neighbour lists instead of the cell neighbourhood, and leaving a shell replaces
// the cell crossings. The default (false) compiles none of it.
template <class Rule, class Model = SmoothSpheres, bool Shells = false>
class EventEngine {
 public:
  using Id = std::int32_t;
  static constexpr bool kRough = Model::kRough;
  // 3 for spheres, 2 for disks (rules/grain_model.hpp: z = 0 exactly, a grid without z axis).
  static constexpr int kDim = model_dimension<Model>;
  using Grid = ShearedCellGridD<kDim>;
  static constexpr bool kMix = Model::kMixture;
  static constexpr bool kShells = Shells;
  static_assert(!kShells || (kDim == 3 && !kMix),
                "neighbour shells: 3-D spheres of one size only (no disks, no mixtures)");

  EventEngine(const SystemState& s, const Rule& rule, const EngineOptions& opt = {})
      : EventEngine(s, rule, Model{}, opt) {}
  EventEngine(const EngineImage& img, const Rule& rule, const EngineOptions& opt = {})
      : EventEngine(img, rule, Model{}, opt) {}

  // Rough spheres take their angular velocities from s.omega (zero when it is empty).
  EventEngine(const SystemState& s, const Rule& rule, const Model& model,
              const EngineOptions& opt = {})
      : rule_(rule), model_(model), opt_(opt) {
    load_state(s);
  }
  // The same engine, bit for bit, from a state that is given up: its arrays are released as
  // soon as the engine has copied them (a stage change of 10^6 grains would otherwise hold the
  // 68 MB state beside the whole new engine).
  EventEngine(SystemState&& s, const Rule& rule, const Model& model, const EngineOptions& opt = {})
      : rule_(rule), model_(model), opt_(opt) {
    load_state(s);
  }
  EventEngine(SystemState&& s, const Rule& rule, const EngineOptions& opt = {})
      : EventEngine(std::move(s), rule, Model{}, opt) {}

  EventEngine(const EngineImage& img, const Rule& rule, const Model& model,
              const EngineOptions& opt = {})
      : rule_(rule), model_(model), opt_(opt) {
    check_model();
    opt_.sigma = img.sigma;
    const std::size_t n = img.particles.size();
    if (n < 2) throw std::invalid_argument("engine image: need at least 2 particles");
    check_image_engine(img, n);
    if (img.events.size() != n || img.image.size() != n || img.last_collision.size() != n ||
        (!img.order.empty() && img.order.size() != n)) {
      throw std::invalid_argument("engine image: particle arrays differ in length");
    }
    if (kRough && img.omega.size() != n) {
      throw std::invalid_argument("engine image: a rough-sphere engine needs " + std::to_string(n) +
                                  " angular velocities, the image has " +
                                  std::to_string(img.omega.size()));
    }
    if constexpr (kMix) load_sizes(img.diameter, img.mass, img.species, n, img.growth);
    setup_geometry(img.le.L, img.le.shear_rate, img.le.gamma0, n);
    le_ = img.le;
    restore_order(img.order, n);
    if constexpr (kDim == 2) {
      for (std::size_t i = 0; i < n; ++i) check_planar(i, img.particles[i].r, img.particles[i].v);
    }
    p_.resize(n);
    ev_.resize(n);
    cold_.resize(n);
    if constexpr (kRough) {
      omega_.resize(n);
      for (std::size_t k = 0; k < n; ++k) omega_[k] = img.omega[order_[k]];
    }
    if constexpr (kMix) {
      for (std::size_t k = 0; k < n; ++k) {
        mix_.diam[k] = img.diameter[order_[k]];
        mix_.mass[k] = img.mass[order_[k]];
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      const Id o = order_[k];
      p_[k] = img.particles[o];
      ev_[k] = to_node(img.events[o]);
      cold_[k].image = img.image[o];
      cold_[k].last = img.last_collision[o];
    }
    restore_tail(img);
    if constexpr (kShells) {
      for (std::size_t k = 0; k < n; ++k) {
        const double tb = img.shell_built[order_[k]];
        shells_.place(static_cast<Id>(k), img.shell_centre[order_[k]], tb, le_.strain(tb),
                      le_.shear_rate);
      }
      if (sheared_) {
        relink_shells<true>();
      } else {
        relink_shells<false>();
      }
      if (shell_checksum() != img.shell_lists) {
        throw std::invalid_argument(
            "engine image: the neighbour-shell lists rebuilt from the image differ from the "
            "lists of the engine that wrote it (checksum); the image is damaged or was written "
            "by an incompatible build");
      }
    }
    reset_queue();
  }

  // The same engine as from the whole image, read a piece at a time (a resume then holds the
  // engine and one piece, not the engine beside its 136 B-a-grain image). Mixtures are not
  // read this way (their image is whole: its sizes come with the head).
  EventEngine(const EngineImagePieces& src, const Rule& rule, const Model& model,
              const EngineOptions& opt = {})
      : rule_(rule), model_(model), opt_(opt) {
    static_assert(!kMix, "a mixture's engine is made from its whole image");
    check_model();
    if constexpr (kShells) {
      throw std::invalid_argument(
          "engine image: the neighbour-shell engine cannot continue from an image (its shells "
          "are not in it); continue with the cell engine");
    }
    const EngineImage& head = src.head;
    opt_.sigma = head.sigma;
    const std::size_t n = src.n;
    if (n < 2) throw std::invalid_argument("engine image: need at least 2 particles");
    if (kRough && !src.has_omega) {
      throw std::invalid_argument("engine image: a rough-sphere engine needs " + std::to_string(n) +
                                  " angular velocities, the image has 0");
    }
    setup_geometry(head.le.L, head.le.shear_rate, head.le.gamma0, n);
    le_ = head.le;
    restore_order(src.has_order ? src.piece(0, n, kImageOrder).order : std::vector<Id>{}, n);
    p_.resize(n);
    ev_.resize(n);
    cold_.resize(n);
    if constexpr (kRough) omega_.resize(n);
    const std::size_t rows = std::max<std::size_t>(src.rows, 1);
    unsigned parts = kImageParticles | kImageEvents | kImageImage | kImageLastCollision;
    if constexpr (kRough) parts |= kImageOmega;
    for (std::size_t b = 0; b < n; b += rows) {
      const std::size_t e = std::min(n, b + rows);
      const EngineImage img = src.piece(b, e, parts);
      if (img.particles.size() != e - b || img.events.size() != e - b ||
          img.image.size() != e - b || img.last_collision.size() != e - b ||
          (kRough && img.omega.size() != e - b)) {
        throw std::invalid_argument("engine image: a piece has the wrong number of rows");
      }
      for (std::size_t j = 0; j < e - b; ++j) {
        const std::size_t o = b + j;
        if constexpr (kDim == 2) check_planar(o, img.particles[j].r, img.particles[j].v);
        const Id k = rank_[o];
        p_[k] = img.particles[j];
        ev_[k] = to_node(img.events[j]);
        cold_[k].image = img.image[j];
        cold_[k].last = img.last_collision[j];
        if constexpr (kRough) omega_[k] = img.omega[j];
      }
    }
    restore_tail(head);
    reset_queue();
  }
  EventEngine(const EngineImagePieces& src, const Rule& rule, const EngineOptions& opt = {})
      : EventEngine(src, rule, Model{}, opt) {}

  EngineImage image() const {
    const std::size_t n = p_.size();
    EngineImage img;
    img.particles.resize(n);
    img.events.resize(n);
    img.image.resize(n);
    img.last_collision.resize(n);
    img.order.assign(order_.begin(), order_.end());
    for (std::size_t k = 0; k < n; ++k) {
      const Id o = order_[k];
      img.particles[o] = p_[k];
      EventSlot e = to_slot(ev_[k]);
      if (e.partner >= 0) e.partner = order_[e.partner];
      if (e.partner2 >= 0) e.partner2 = order_[e.partner2];
      img.events[o] = e;
      img.image[o] = cold_[k].image;
      img.last_collision[o] = cold_[k].last;
    }
    img.le = le_;
    img.t_now = t_now_;
    img.t_base = t_base_;
    img.acc = acc_;
    img.stats = stats_;
    img.schedule = schedule_;
    img.sigma = opt_.sigma;
    if constexpr (kRough) {
      img.omega.resize(n);
      for (std::size_t k = 0; k < n; ++k) img.omega[order_[k]] = omega_[k];
    }
    if constexpr (kMix) {
      img.diameter.resize(n);
      img.mass.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        img.diameter[order_[k]] = mix_.diam[k];
        img.mass[order_[k]] = mix_.mass[k];
      }
      img.species = mix_.species;
      img.growth = mix_.growth;
    }
    if constexpr (kShells) {
      img.shell_centre.resize(n);
      img.shell_built.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        img.shell_centre[order_[k]] = shells_.centre(static_cast<Id>(k));
        img.shell_built[order_[k]] = shells_.built(static_cast<Id>(k));
      }
      img.shell_skin = opt_.shell_skin;
      img.shell_strain_span = opt_.shell_strain_span;
      img.shell_lists = shell_checksum();
    }
    return img;
  }

  // A piece of image() without the whole copy (a streamed checkpoint writes it a piece at a
  // time): the scalars, and rows [begin, end) (original ids) of the per-grain arrays whose bit
  // is set in `parts` (EngineImagePart; the others left empty); `order` holds order[begin..end).
  EngineImage image(std::size_t begin, std::size_t end, unsigned parts) const {
    const std::size_t n = p_.size();
    if (begin > end || end > n) throw std::out_of_range("engine: image rows out of range");
    const std::size_t m = end - begin;
    EngineImage img;
    if (parts & kImageParticles) img.particles.resize(m);
    if (parts & kImageEvents) img.events.resize(m);
    if (parts & kImageImage) img.image.resize(m);
    if (parts & kImageLastCollision) img.last_collision.resize(m);
    if (parts & kImageOrder) img.order.assign(order_.begin() + begin, order_.begin() + end);
    for (std::size_t j = 0; j < m; ++j) {
      const Id k = rank_[begin + j];
      if (parts & kImageParticles) img.particles[j] = p_[k];
      if (parts & kImageEvents) {
        EventSlot e = to_slot(ev_[k]);
        if (e.partner >= 0) e.partner = order_[e.partner];
        if (e.partner2 >= 0) e.partner2 = order_[e.partner2];
        img.events[j] = e;
      }
      if (parts & kImageImage) img.image[j] = cold_[k].image;
      if (parts & kImageLastCollision) img.last_collision[j] = cold_[k].last;
    }
    img.le = le_;
    img.t_now = t_now_;
    img.t_base = t_base_;
    img.acc = acc_;
    img.stats = stats_;
    img.schedule = schedule_;
    img.sigma = opt_.sigma;
    if constexpr (kRough) {
      if (parts & kImageOmega) {
        img.omega.resize(m);
        for (std::size_t j = 0; j < m; ++j) img.omega[j] = omega_[rank_[begin + j]];
      }
    }
    if constexpr (kMix) {
      img.growth = mix_.growth;
      if (parts & kImageSizes) {
        img.diameter.resize(m);
        img.mass.resize(m);
        for (std::size_t j = 0; j < m; ++j) {
          img.diameter[j] = mix_.diam[rank_[begin + j]];
          img.mass[j] = mix_.mass[rank_[begin + j]];
        }
        if (!mix_.species.empty()) {
          img.species.assign(mix_.species.begin() + begin, mix_.species.begin() + end);
        }
      }
    }
    if constexpr (kShells) {
      img.shell_skin = opt_.shell_skin;
      img.shell_strain_span = opt_.shell_strain_span;
      if (parts & kImageShells) {
        img.shell_centre.resize(m);
        img.shell_built.resize(m);
        for (std::size_t j = 0; j < m; ++j) {
          img.shell_centre[j] = shells_.centre(rank_[begin + j]);
          img.shell_built[j] = shells_.built(rank_[begin + j]);
        }
      }
      if (parts & kImageShellSum) img.shell_lists = shell_checksum();
    }
    return img;
  }

  // Process events until the collision count reaches `collision_target`, the absolute time
  // reaches `time_target` (the clock then stands exactly there), or *stop becomes non-zero.
  StopReason run(std::uint64_t collision_target, double time_target = kNever,
                 const volatile std::sig_atomic_t* stop = nullptr) {
    return sheared_ ? run_impl<true>(collision_target, time_target, stop)
                    : run_impl<false>(collision_target, time_target, stop);
  }

  // --- Observation (read-only: never changes the trajectory) ---
  double time() const { return t_base_ + t_now_; }
  std::uint64_t collisions() const { return acc_.collisions; }
  std::size_t size() const { return p_.size(); }
  double box() const { return le_.L; }
  double shear_rate() const { return le_.shear_rate; }
  double strain() const { return le_.strain(t_now_); }
  const EngineStats& stats() const { return stats_; }
  std::uint32_t collision_count(Id i) const { return p_[rank_[i]].count; }
  const Rule& rule() const { return rule_; }
  const Model& model() const { return model_; }
  // Moment of inertia of one sphere (m = 1): q sigma^2 / 4 for rough spheres, 0 for smooth ones.
  double inertia() const {
    if constexpr (kRough) {
      return model_.inertia_q * opt_.sigma * opt_.sigma / 4;
    } else {
      return 0;
    }
  }
  const Grid& grid() const { return grid_; }

  // All spheres at the current time, in the primary cell (indexed by original id).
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
    for (std::size_t k = 0; k < n; ++k) {
      const Id i = order_[k];
      out.r[i] = p_[k].position_at(t_now_);
      out.v[i] = p_[k].v;
      out.image[i] = cold_[k].image;
      wrap_into_cell(out.r[i], out.v[i], le_, gamma, &out.image[i]);
    }
    out.inertia = inertia();
    if constexpr (kRough) {
      out.omega.resize(n);
      for (std::size_t k = 0; k < n; ++k) out.omega[order_[k]] = omega_[k];
    } else {
      out.omega.clear();
    }
    if constexpr (kMix) {
      out.diameter.resize(n);
      out.mass.resize(n);
      const double scale = 1.0 + mix_.growth * t_now_;
      for (std::size_t k = 0; k < n; ++k) {
        out.diameter[order_[k]] = mix_.diam[k] * scale;
        out.mass[order_[k]] = mix_.mass[k];
      }
      out.species = mix_.species;
    } else {
      out.diameter.clear();
      out.mass.clear();
      out.species.clear();
    }
  }
  Snapshot snapshot() const {
    Snapshot s;
    snapshot(s);
    return s;
  }
  // Rows [begin, end) (original ids) of snapshot(), the same values bit for bit, and its scalars:
  // a snapshot in pieces (SnapshotPieces) without the whole copy.
  void snapshot_rows(std::size_t begin, std::size_t end, Snapshot& out) const {
    if (begin > end || end > p_.size())
      throw std::out_of_range("engine: snapshot rows out of range");
    const std::size_t m = end - begin;
    out.L = le_.L;
    out.shear_rate = le_.shear_rate;
    out.offset = le_.offset_mod_L(t_now_);
    out.time = time();
    out.collisions = acc_.collisions;
    out.r.resize(m);
    out.v.resize(m);
    out.image.resize(m);
    const double gamma = le_.strain(t_now_);
    // Original ids are scattered over the internal order: fetch a few rows ahead.
    constexpr std::size_t kAhead = 16;
    for (std::size_t j = 0; j < m; ++j) {
      if (j + kAhead < m) {
        const Id ka = rank_[begin + j + kAhead];
        __builtin_prefetch(&p_[ka]);
        __builtin_prefetch(&cold_[ka]);
      }
      const Id k = rank_[begin + j];
      out.r[j] = p_[k].position_at(t_now_);
      out.v[j] = p_[k].v;
      out.image[j] = cold_[k].image;
      wrap_into_cell(out.r[j], out.v[j], le_, gamma, &out.image[j]);
    }
    out.inertia = inertia();
    if constexpr (kRough) {
      out.omega.resize(m);
      for (std::size_t j = 0; j < m; ++j) out.omega[j] = omega_[rank_[begin + j]];
    } else {
      out.omega.clear();
    }
    if constexpr (kMix) {
      out.diameter.resize(m);
      out.mass.resize(m);
      const double scale = 1.0 + mix_.growth * t_now_;
      for (std::size_t j = 0; j < m; ++j) {
        out.diameter[j] = mix_.diam[rank_[begin + j]] * scale;
        out.mass[j] = mix_.mass[rank_[begin + j]];
      }
      if (mix_.species.empty()) {
        out.species.clear();
      } else {
        out.species.assign(mix_.species.begin() + begin, mix_.species.begin() + end);
      }
    } else {
      out.diameter.clear();
      out.mass.clear();
      out.species.clear();
    }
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
    st.omega = std::move(s.omega);
    st.diameter = std::move(s.diameter);
    st.mass = std::move(s.mass);
    st.species = std::move(s.species);
    st.last_collision.resize(p_.size());
    for (std::size_t k = 0; k < p_.size(); ++k)
      st.last_collision[order_[k]] = cold_[k].last + t_base_;
    return st;
  }

  // state(), with the engine's memory given back while the state is built: the events, queue,
  // grid and scratch first, the rest once copied (a stage change then holds the state beside
  // at most the part of the engine it is read from, not beside the whole engine). Afterwards
  // the engine is empty (size 0): only destroy it or assign to it.
  SystemState release_state() {
    release(ev_);
    queue_ = CalendarCore<EventNode>{};
    grid_ = Grid{};
    release(res_);
    release(hits_);
    release(big_);
    release(rb_later_);
    if constexpr (kShells) shells_ = NeighbourShells{};
    SystemState st = state();
    release(p_);
    release(cold_);
    release(omega_);
    release(order_);
    release(rank_);
    if constexpr (kMix) mix_ = MixtureData{};
    return st;
  }

  // Running sums brought up to the current time (the open free flights included).
  Accumulators accumulators() const {
    Accumulators a = acc_;
    if constexpr (kMix) {
      for (std::size_t k = 0; k < p_.size(); ++k) {
        a.kinetic += mix_.mass[k] * kinetic_integral(p_[k], t_now_ - p_[k].t, le_.shear_rate);
      }
    } else {
      for (const Particle& p : p_) a.kinetic += kinetic_integral(p, t_now_ - p.t, le_.shear_rate);
    }
    a.time = time();
    return a;
  }

  std::size_t bytes() const {
    return p_.capacity() * sizeof(Particle) + ev_.capacity() * sizeof(EventNode) +
           cold_.capacity() * sizeof(Cold) + (order_.capacity() + rank_.capacity()) * sizeof(Id) +
           grid_.bytes() + queue_.bytes() + sizeof(buf_) + res_.capacity() * sizeof(double) +
           hits_.capacity() * sizeof(Id) + omega_.capacity() * sizeof(Vec3) + mixture_bytes() +
           shell_bytes();
  }
  double bytes_per_particle() const { return static_cast<double>(bytes()) / p_.size(); }
  std::size_t shell_bytes() const {
    if constexpr (kShells) {
      return shells_.bytes();
    } else {
      return 0;
    }
  }
  // Neighbour shells: the mean list length (0 for the cell engine).
  double mean_shell_neighbours() const {
    if constexpr (kShells) {
      return shells_.mean_count();
    } else {
      return 0;
    }
  }
  // Neighbour shells, for the tests: "" if the lists are symmetric, every sphere is inside its
  // shell now and every pair whose centres are within sigma + skin now (lab frame, Lees-Edwards
  // minimum image) is listed; otherwise what is wrong. O(N^2).
  std::string check_shells() const {
    if constexpr (kShells) {
      return check_shells_impl();
    } else {
      return "";
    }
  }
  std::size_t mixture_bytes() const {
    if constexpr (kMix) {
      return (mix_.diam.capacity() + mix_.mass.capacity()) * sizeof(double) +
             mix_.species.capacity() * sizeof(std::int32_t);
    } else {
      return 0;
    }
  }

  // Mixtures: the present diameter of sphere i (original id) and its mass (sigma and 1 for
  // identical spheres).
  double diameter(Id i) const {
    if constexpr (kMix) {
      return mix_.diam[rank_[i]] * (1.0 + mix_.growth * t_now_);
    } else {
      return opt_.sigma;
    }
  }
  double mass(Id i) const {
    if constexpr (kMix) {
      return mix_.mass[rank_[i]];
    } else {
      return 1.0;
    }
  }

 private:
  // Upper bound on the members of one cell (hard spheres: 8 in a cell of side < 1.155 sigma;
  // generous for round-off and overlapping starts) times the largest block (4 x 4 x 4 cells).
  static constexpr int kBuf = 2048;

  static constexpr Id kNoId = -1;

  // The constructor from a state; S = SystemState (not const): the state is given up, each of
  // its arrays released once copied (the engine is the same either way).
  template <class S>
  void load_state(S& s) {
    constexpr bool kGiveUp = !std::is_const_v<S>;
    check_model();
    const std::size_t n = s.size();
    if (n < 2) throw std::invalid_argument("engine: need at least 2 particles");
    if (s.v.size() != n)
      throw std::invalid_argument("engine: positions and velocities differ in count");
    if constexpr (kDim == 2) {
      for (std::size_t i = 0; i < n; ++i) check_planar(i, s.r[i], s.v[i]);
    }
    if constexpr (kRough) {
      if (!s.omega.empty() && s.omega.size() != n)
        throw std::invalid_argument("engine: positions and angular velocities differ in count");
    }
    if constexpr (kMix) load_sizes(s.diameter, s.mass, s.species, n, model_.growth);
    setup_geometry(s.L, s.shear_rate, s.strain, n);
    // Nothing below refuses the state: from here on, a state given up is released as it goes.
    if constexpr (kGiveUp) {
      release(s.diameter);
      release(s.mass);
      release(s.species);
    }
    t_base_ = s.time;
    t_now_ = 0;
    acc_.collisions = s.collisions;
    p_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      p_[i].r = s.r[i];
      p_[i].v = s.v[i];
      p_[i].t = 0;
    }
    if constexpr (kGiveUp) {
      release(s.r);
      release(s.v);
    }
    cold_.assign(n, Cold{});
    for (std::size_t i = 0; i < n; ++i) {
      if (s.image.size() == n) cold_[i].image = s.image[i];
      if (s.last_collision.size() == n) cold_[i].last = s.last_collision[i] - t_base_;
    }
    if constexpr (kGiveUp) {
      release(s.image);
      release(s.last_collision);
    }
    ev_.assign(n, EventNode{});
    if constexpr (kRough) {
      omega_.assign(n, Vec3{});
      for (std::size_t i = 0; i < s.omega.size(); ++i) omega_[i] = s.omega[i];
    }
    if constexpr (kGiveUp) release(s.omega);
    identity_order(n);
    for (std::size_t i = 0; i < n; ++i) {
      wrap_into_cell(p_[i].r, p_[i].v, le_, le_.gamma0, &cold_[i].image);
    }
    schedule_ = RebuildSchedule::make(le_, acc_.collisions, n, opt_.rebase_every_collisions);
    if (sheared_) {
      rebuild_all<true>();
    } else {
      rebuild_all<false>();
    }
  }

  template <class V>
  static void release(V& v) {
    V().swap(v);
  }

  void setup_geometry(double L, double shear_rate, double strain, std::size_t n) {
    if (!(L > 0)) throw std::invalid_argument("engine: box side must be positive");
    if (n > static_cast<std::size_t>(INT32_MAX / 2))
      throw std::invalid_argument("engine: too many particles");
    le_ = LeesEdwards{L, shear_rate, reduced_strain(strain)};
    inv_L_ = 1.0 / L;
    half_L_ = 0.5 * L;
    sigma2_ = opt_.sigma * opt_.sigma;
    // A static offset (a = 0, strain != 0) needs the sheared cell widths too.
    sheared_ = shear_rate != 0 || le_.gamma0 != 0;
    if constexpr (kMix) {
      grid_.init(L, sheared_, mix_.grid_sigma, static_cast<Id>(n));
    } else if constexpr (kShells) {
      const double skin = opt_.shell_skin * opt_.sigma;
      shells_.init(n, opt_.sigma, skin, opt_.shell_strain_span, L);
      grid_.init(L, sheared_, NeighbourShells::grid_distance(opt_.sigma, skin), static_cast<Id>(n));
    } else {
      grid_.init(L, sheared_, opt_.sigma, static_cast<Id>(n));
    }
    renumber_ = opt_.renumber > 0 || (opt_.renumber < 0 && n >= EngineOptions::kRenumberAuto);
    // Beyond the caches, fetching ahead for the next events pays; within them it only costs.
    prefetch_level_ = opt_.prefetch >= 0 ? opt_.prefetch : 3;
    avx2_ = opt_.avx2 != 0 && simd_scan::avx2_available();
  }

  void check_model() const {
    if constexpr (kRough) {
      if (const auto bad = model_.problem()) {
        throw std::invalid_argument("engine: rough spheres: " + std::string(bad->first) + " " +
                                    bad->second);
      }
    }
    if constexpr (kMix) {
      if (const auto bad = model_.problem()) {
        throw std::invalid_argument("engine: mixture: " + std::string(bad->first) + " " +
                                    bad->second);
      }
    }
  }

  // Mixtures: the per-grain sizes (original order = internal order before any renumbering) and
  // the cell grid's contact distance, the largest diameter the run reaches.
  void load_sizes(const std::vector<double>& d, const std::vector<double>& m,
                  const std::vector<std::int32_t>& species, std::size_t n, double growth) {
    if (d.size() != n || m.size() != n) {
      throw std::invalid_argument("engine: a mixture needs a diameter and a mass for each of the " +
                                  std::to_string(n) + " spheres (got " + std::to_string(d.size()) +
                                  " diameters, " + std::to_string(m.size()) + " masses)");
    }
    if (!species.empty() && species.size() != n)
      throw std::invalid_argument("engine: mixture: species labels differ in count");
    mix_.diam.resize(n);
    mix_.mass.resize(n);
    double dmax = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(d[i] > 0) || !(m[i] > 0) || !std::isfinite(d[i]) || !std::isfinite(m[i])) {
        throw std::invalid_argument("engine: mixture: sphere " + std::to_string(i) +
                                    " has diameter " + std::to_string(d[i]) + " and mass " +
                                    std::to_string(m[i]) + " (both must be positive)");
      }
      mix_.diam[i] = d[i];
      mix_.mass[i] = m[i];
      dmax = std::max(dmax, d[i]);
    }
    mix_.species = species;
    mix_.growth = growth;
    mix_.grid_sigma = std::max(dmax, model_.grid_diameter);
  }

  // d = 2: every position and velocity must lie in the x-y plane (z = 0 exactly).
  static void check_planar(std::size_t i, const Vec3& r, const Vec3& v) {
    if (r.z != 0 || v.z != 0) {
      throw std::invalid_argument(
          "engine: hard disks (d = 2) need z = 0 and v_z = 0 exactly; grain " + std::to_string(i) +
          " has z = " + std::to_string(r.z) + ", v_z = " + std::to_string(v.z));
    }
  }

  void identity_order(std::size_t n) {
    order_.resize(n);
    rank_.resize(n);
    for (std::size_t i = 0; i < n; ++i) order_[i] = rank_[i] = static_cast<Id>(i);
  }
  // An image's numbering (order[k] = original id of internal sphere k; empty: the identity).
  void restore_order(const std::vector<Id>& order, std::size_t n) {
    identity_order(n);
    if (order.empty()) return;
    std::vector<char> seen(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      const Id o = order[k];
      if (o < 0 || static_cast<std::size_t>(o) >= n || seen[o]) {
        throw std::invalid_argument("engine image: order is not a permutation");
      }
      seen[o] = 1;
      order_[k] = o;
      rank_[o] = static_cast<Id>(k);
    }
  }

  // What both image constructors do once the per-sphere rows are in place (their partners still
  // original ids): partners to internal ids, the clocks, accumulators, statistics and schedule
  // of the image's head, and the grid.
  void restore_tail(const EngineImage& head) {
    const std::size_t n = p_.size();
    for (std::size_t k = 0; k < n; ++k) {
      EventNode& e = ev_[k];
      if (e.partner >= 0) e.partner = rank_[e.partner];
      if (e.partner2 >= 0) e.partner2 = rank_[e.partner2];
    }
    t_now_ = head.t_now;
    t_base_ = head.t_base;
    acc_ = head.acc;
    stats_ = head.stats;
    schedule_ = head.schedule;
    for (std::size_t i = n; i-- > 0;) grid_.insert(static_cast<Id>(i), p_[i].cell);
  }

  template <bool S>
  PairKernel<S> kernel() const {
    return PairKernel<S>::make(le_, inv_L_, sigma2_);
  }

  template <bool S>
  StopReason run_impl(std::uint64_t collision_target, double time_target,
                      const volatile std::sig_atomic_t* stop) {
    std::uint32_t poll = 0;
    PairKernel<S> k = kernel<S>();
    for (;;) {
      if (acc_.collisions >= collision_target) return StopReason::kCollisions;
      if (stop != nullptr && (++poll & 1023u) == 0 && *stop != 0) return StopReason::kSignal;
      const Id i = queue_.top(ev_.data());
      const double te = i == kNoId ? kNever : ev_[i].key;
      const double tw = schedule_.wrap_time;
      const double t_stop = time_target - t_base_;
      if (te == kNever && tw == kNever) return StopReason::kNoEvents;
      if (std::min(te, tw) > t_stop) {
        if (t_stop > t_now_) t_now_ = t_stop;
        return StopReason::kTime;
      }
      if (tw <= te) {
        rebuild_at<S>(tw, true);
        k = kernel<S>();
        continue;
      }
      queue_.pop_top(ev_.data(), i);
      anticipate();
      if (te > t_now_) t_now_ = te;
      ++stats_.events;
      process(k, i);
      if (acc_.collisions >= schedule_.rebase_at_collisions) {
        rebuild_at<S>(t_now_, false);
        k = kernel<S>();
      }
    }
  }

  // Software pipelining across events: while this event is processed, fetch what the next ones
  // will touch. The next event is most likely the current bucket's heap top, the one after it one
  // of the top's children: their records are requested now; for the top, whose record was
  // requested one event ago, also its partner's record and the cells its event will scan.
  // Only hints: a wrong guess costs a little bandwidth, never a result.
  void anticipate() {
    queue_.prewalk(ev_.data());
    const Id nx = queue_.peek(0);
    if (nx == kNoId) return;
    __builtin_prefetch(&ev_[nx]);
    __builtin_prefetch(&p_[nx]);
    if constexpr (kShells) {  // its list and centre, and its partner's (any event reads them)
      shells_.prefetch(nx);
      const Id q = ev_[nx].partner;
      if (q >= 0) shells_.prefetch(q);
    }
    if (prefetch_level_ < 1) return;
    if (prefetch_level_ & 1) {
      for (std::size_t c = 1; c <= 2; ++c) {
        const Id m = queue_.peek(c);
        if (m == kNoId) break;
        __builtin_prefetch(&ev_[m]);
        __builtin_prefetch(&p_[m]);
      }
    }
    const EventNode& e = ev_[nx];
    if (e.t_coll <= e.t_cross) {
      if ((prefetch_level_ & 2) && e.partner >= 0) {
        __builtin_prefetch(&p_[e.partner]);
        __builtin_prefetch(&ev_[e.partner]);
        // A collision writes both cold records (last collision time).
        __builtin_prefetch(&cold_[nx], 1);
        __builtin_prefetch(&cold_[e.partner], 1);
      }
      if constexpr (!kShells) {
        if (prefetch_level_ & 4) grid_.prefetch(grid_.block_around(p_[nx].cell));
      }
    } else if (!kShells && (prefetch_level_ & 4)) {
      const Id cell = p_[nx].cell;
      grid_.prefetch(grid_.block_entering(grid_.neighbour(cell, e.face), e.face));
    }
  }

  template <bool S>
  void process(const PairKernel<S>& k, Id i) {
    EventNode& e = ev_[i];
    if (e.t_coll <= e.t_cross) {
      const Id j = e.partner;
      if (p_[j].count != e.partner_count) {
        ++stats_.stale;
        if (!promote_second(e)) predict_one(k, i);
        schedule(i);
        return;
      }
      collide_pair(i, j, t_now_);
      predict_two(k, i, j);
      schedule(i);
      schedule(j);
    } else if constexpr (kShells) {
      leave_shell(k, i);
    } else {
      cross(k, i);
    }
  }

  // The best candidate is stale: the second best becomes the best if it is known and still
  // valid. Every pair i tested since its last full prediction is in (best, second), and every
  // pair tested since by the other sphere is held by that sphere, so nothing is missed.
  bool promote_second(EventNode& e) {
    const Id k = e.partner2;
    if (k == EventSlot::kUnknown || (k >= 0 && p_[k].count != e.partner_count2)) return false;
    e.t_coll = e.t_coll2;
    e.partner = k;
    e.partner_count = e.partner_count2;
    e.t_coll2 = kNever;
    e.partner2 = EventSlot::kUnknown;
    ++stats_.promoted;
    return true;
  }

  void advance(Id i, double t) {
    Particle& p = p_[i];
    const double dt = t - p.t;
    if (dt != 0) {
      if constexpr (kMix) {
        acc_.kinetic += mix_.mass[i] * kinetic_integral(p, dt, le_.shear_rate);
      } else {
        acc_.kinetic += kinetic_integral(p, dt, le_.shear_rate);
      }
      p.r += p.v * dt;
    }
    p.t = t;
    // Inside the primary cell (almost always): wrap_into_cell() would change no bit (ny = 0,
    // kx = kz = +0, r.x - 0 = r.x), so skip it; the test is its own arithmetic (the same
    // products r * inv_L), without its call and its division.
    {
      const double h = half_L_;
      const bool inside = (p.r.y < h) & (p.r.y >= -h) & (p.r.x < h) & (p.r.z < h) &
                          (std::fabs(p.r.x * inv_L_) < 0.5) & (std::fabs(p.r.z * inv_L_) < 0.5);
      if (inside) [[likely]]
        return;
    }
    // The image counters change only when the sphere wraps (rarely): count into a local and
    // touch the cold record only then (it is usually not in cache).
    std::array<std::int32_t, 3> d{0, 0, 0};
    wrap_into_cell(p.r, p.v, le_, le_.strain(t), &d);
    if ((d[0] | d[1] | d[2]) != 0) [[unlikely]] {
      for (int a = 0; a < 3; ++a) cold_[i].image[a] += d[a];
    }
  }

  void collide_pair(Id i, Id j, double t) {
    advance(i, t);
    advance(j, t);
    const CollisionOutcome out = [&] {
      if constexpr (kMix) {
        const double s0 = 0.5 * (mix_.diam[i] + mix_.diam[j]);
        return collide_mixture(p_[i], p_[j], mix_.mass[i], mix_.mass[j], s0 * mix_.growth, t, le_,
                               inv_L_, rule_, t - cold_[i].last, t - cold_[j].last);
      } else if constexpr (kRough) {
        return collide_rough(p_[i], p_[j], omega_[i], omega_[j], t, le_, inv_L_, rule_, model_,
                             opt_.sigma, t - cold_[i].last, t - cold_[j].last);
      } else {
        return collide(p_[i], p_[j], t, le_, inv_L_, rule_, t - cold_[i].last, t - cold_[j].last);
      }
    }();
    cold_[i].last = t;
    cold_[j].last = t;
    ++acc_.collisions;
    ++stats_.collisions;
    acc_.energy_loss += out.loss;
    acc_.virial += Sym3::outer(out.contact, out.impulse);
  }

  // The members of a block of cells (in buf_; in big_ in the pathological case of more).
  const Id* collect(const typename Grid::Block& blk, Id& n) {
    n = grid_.gather(blk, buf_.data(), kBuf);
    if (n >= 0) return buf_.data();
    big_.resize(p_.size());
    n = grid_.gather(blk, big_.data(), static_cast<Id>(big_.size()));
    return big_.data();
  }

  // Room for the kernel results of n lanes (and the hit list of as many candidates).
  double* scratch(Id n) {
    if (res_.size() < static_cast<std::size_t>(n)) [[unlikely]] {
      res_.resize(std::max<std::size_t>(static_cast<std::size_t>(n), 2 * res_.size() + 256));
      hits_.resize(res_.size());
    }
    return res_.data();
  }

  void prefetch(const Id* ids, Id n) const {
    for (Id m = 0; m < n; ++m) __builtin_prefetch(&p_[ids[m]]);
  }

#if GRANSHEAR_SSE2
  // First pass of a two-pass scan (simd_scan.hpp): sphere a against the candidates
  // ids[0, n_even), the results in res, the even indices of the pairs with a finite lane in
  // hits_[0, hits).
  struct KernelPass {
    const double* res;
    Id hits;
  };
  template <bool S>
  [[gnu::always_inline]] KernelPass kernel_pairs(const PairKernel<S>& k, const Particle& pa,
                                                 const Id* ids, Id n_even) {
    double* res = scratch(n_even);
    Id* hit = hits_.data();
#if GRANSHEAR_AVX2
    if (avx2_ && n_even >= 4)
      return {res, simd_scan::one_against_quads(k, pa, p_.data(), ids, n_even, res, hit)};
#endif
    return {res, simd_scan::one_against_pairs(k, pa, p_.data(), ids, n_even, res, hit)};
  }
#endif

#if GRANSHEAR_SSE2
  // simd_scan::pair_against_each(), its first pairs of candidates in AVX2 if enabled.
  template <bool S>
  [[gnu::always_inline]] Id pair_scan(const PairKernel<S>& k, const Particle& pi,
                                      const Particle& pj, double t, const Id* ids, Id n,
                                      double* res) {
    Id* hit = hits_.data();
#if GRANSHEAR_AVX2
    if (avx2_ && n >= 2)
      return simd_scan::pair_against_pairs(k, pi, pj, t, p_.data(), ids, n, res, hit);
#endif
    return simd_scan::pair_against_each(k, pi, pj, t, p_.data(), ids, n, res, hit);
  }
#endif

  // Offer the candidates ids[0, n) to sphere i (at any local time <= t_now).
  // Mixtures: the pair test with the pair's contact distance (a sphere never meets itself).
  template <bool S>
  [[gnu::always_inline]] double mix_time(const PairKernel<S>& k, Id a, Id b) const {
    if (a == b) return kNever;
    return mixture_pair_time(k, p_[a], p_[b], 0.5 * (mix_.diam[a] + mix_.diam[b]), mix_.growth);
  }

  template <bool S>
  void scan_one(const PairKernel<S>& k, Id i, const Id* ids, Id n, BestCandidates& b) {
    if constexpr (kMix) {
      // (Offering kNever changes nothing: only finite times are offered.)
      for (Id m = 0; m < n; ++m) {
        const double t = mix_time(k, i, ids[m]);
        if (t < kNever) b.offer(t, ids[m], p_[ids[m]].count);
      }
      stats_.pair_tests += static_cast<std::uint64_t>(n);
      return;
    }
    const Particle& pi = p_[i];
    Id m = 0;
#if GRANSHEAR_SSE2
    // Two passes: the kernel over all pairs of candidates (results kept, the pairs with a
    // finite lane listed without a branch), then the offers for those only. Offering kNever
    // changes nothing, so the offers are those of a single pass, in the same order.
    // (Fewer than two candidates, as for most crossings of a dilute fluid: the scalar loop
    // alone, the same offers.)
    if (n >= 2) {
      const Id n_even = n & ~Id{1};
      const auto [res, hits] = kernel_pairs(k, pi, ids, n_even);
      const Id* hit = hits_.data();
      m = n_even;
      for (Id h = 0; h < hits; ++h) {
        const Id q = hit[h];
        const Id first = ids[q], second = ids[q + 1];
        b.offer(res[q], first, p_[first].count);
        b.offer(res[q + 1], second, p_[second].count);
      }
    }
#endif
    for (; m < n; ++m) {
      const Id j = ids[m];
      const Particle& pj = p_[j];
      b.offer(k(pi, pj), j, pj.count);
    }
    stats_.pair_tests += static_cast<std::uint64_t>(n);
  }

  // Full prediction for i: the 27 cells around it, and its cell exit.
  template <bool S>
  void predict_one(const PairKernel<S>& k, Id i) {
    if constexpr (kShells) {  // the list holds every sphere i can meet before its shell ends
      BestCandidates b;
      scan_one(k, i, shells_.list(i), shells_.count(i), b);
      b.store(ev_[i]);
      set_exit(i);
      return;
    }
    BestCandidates b;
    const auto blk = grid_.block_around(p_[i].cell);
    Id n;
    const Id* ids = collect(blk, n);
    scan_one(k, i, ids, n, b);
    --stats_.pair_tests;  // i itself (the kernel gives kNever for a sphere against itself)
    b.store(ev_[i]);
    set_exit(i);
  }

  // Both spheres of a collision, now at t_now: one scan of the union of their neighbourhoods.
  // Their cells are equal or adjacent along every axis (contact distance <= cell width); the
  // union block is 3 or 4 cells per axis, and every candidate is tested against both (a
  // superset of the pairs needed is harmless: each test is an exact prediction).
  template <bool S>
  void predict_two(const PairKernel<S>& k, Id i, Id j) {
    if constexpr (kMix) {
      predict_two_mixture(k, i, j);
      return;
    }
    if constexpr (kShells) {  // each against its own list (j is in i's list and i in j's)
      const Id* li = shells_.list(i);
      const Id* lj = shells_.list(j);
      const Id ni = shells_.count(i), nj = shells_.count(j);
      prefetch(li, ni);
      prefetch(lj, nj);
      BestCandidates bi, bj;
      scan_one(k, i, li, ni, bi);
      scan_one(k, j, lj, nj, bj);
      bi.store(ev_[i]);
      bj.store(ev_[j]);
      set_exit(i);
      set_exit(j);
      return;
    }
    Id n;
    const Id* ids = gather_two(k, i, j, n);
    if (ids == nullptr) return;
    BestCandidates bi, bj;
    const Particle& pi = p_[i];
    const Particle& pj = p_[j];
    const double t = t_now_;
#if GRANSHEAR_SSE2
    // Two passes as in scan_one(): the kernel for every candidate (lanes i and j), then the
    // offers for the candidates with a finite lane.
    double* res = scratch(2 * n);
    const Id* hit = hits_.data();
    const Id hits = pair_scan(k, pi, pj, t, ids, n, res);
    for (Id h = 0; h < hits; ++h) {
      const Id m = hit[h];
      const Id c = ids[m];
      const std::uint32_t count = p_[c].count;
      bi.offer(res[2 * m], c, count);
      bj.offer(res[2 * m + 1], c, count);
    }
#else
    for (Id m = 0; m < n; ++m) {
      const Id c = ids[m];
      const Particle& pc = p_[c];
      double ti, tj;
      k.two(pi, pj, t, pc, ti, tj);
      bi.offer(ti, c, pc.count);
      bj.offer(tj, c, pc.count);
    }
#endif
    stats_.pair_tests += 2 * static_cast<std::uint64_t>(n) - 2;
    bi.store(ev_[i]);
    bj.store(ev_[j]);
    set_exit_now(i);  // both at t_now (collide_pair() advanced them)
    set_exit_now(j);
  }

  // The set-up shared by predict_two() and predict_two_mixture(): the members of the union of
  // the neighbourhoods of i and j, prefetched; or, if their cells are not adjacent along some
  // axis (never after a collision, kept for safety), nullptr after predicting each alone.
  template <bool S>
  [[gnu::always_inline]] const Id* gather_two(const PairKernel<S>& k, Id i, Id j, Id& n) {
    typename Grid::Block blk;
    if (!grid_.block_union(p_[i].cell, p_[j].cell, blk)) [[unlikely]] {
      predict_one(k, i);
      predict_one(k, j);
      return nullptr;
    }
    const Id* ids = collect(blk, n);
    prefetch(ids, n);
    return ids;
  }

  // predict_two() for mixtures: the same union of neighbourhoods, scalar per-pair tests.
  template <bool S>
  void predict_two_mixture(const PairKernel<S>& k, Id i, Id j) {
    Id n;
    const Id* ids = gather_two(k, i, j, n);
    if (ids == nullptr) return;
    BestCandidates bi, bj;
    for (Id m = 0; m < n; ++m) {
      const Id c = ids[m];
      const double ti = mix_time(k, i, c), tj = mix_time(k, j, c);
      if (ti < kNever) bi.offer(ti, c, p_[c].count);
      if (tj < kNever) bj.offer(tj, c, p_[c].count);
    }
    stats_.pair_tests += 2 * static_cast<std::uint64_t>(n) - 2;
    bi.store(ev_[i]);
    bj.store(ev_[j]);
    set_exit(i);
    set_exit(j);
  }

  void set_exit(Id i) {
    if constexpr (kShells) {  // leaving the shell (t_cross holds it; no face)
      const Particle& p = p_[i];
      ev_[i].t_cross = shells_.exit_time(i, p, le_.strain(p.t), le_.shear_rate);
      ev_[i].face = 0;
      return;
    }
    const Particle& p = p_[i];
    const auto ex =
        grid_.exit(p.cell, p.position_at(t_now_), p.v, le_.strain(t_now_), le_.shear_rate);
    ev_[i].t_cross = t_now_ + ex.dt;
    ev_[i].face = ex.face;
  }

  // set_exit() for a sphere whose record is at t_now (p.t == t_now_: after advance()), from its
  // record's position directly (position_at() would add v * 0).
  void set_exit_now(Id i) {
    if constexpr (kShells) {
      set_exit(i);
    } else {
      const Particle& p = p_[i];
      const double g = le_.strain(t_now_);
      const auto ex = grid_.exit(p.cell, p.r, p.v, g, le_.shear_rate);
      ev_[i].t_cross = t_now_ + ex.dt;
      ev_[i].face = ex.face;
    }
  }

  void schedule(Id i) {
    const EventNode& e = ev_[i];
    const double t = std::min(e.t_coll, e.t_cross);
    queue_.set(ev_.data(), i, t > t_now_ ? t : t_now_);
  }

  template <bool S>
  void cross(const PairKernel<S>& k, Id i) {
    ++stats_.crossings;
    EventNode& e = ev_[i];
    Particle& p = p_[i];
    const Id to = grid_.neighbour(p.cell, e.face);
    // Bring i to the crossing time before predicting it. A prediction takes the minimum image at
    // the later of the two records' times; left at i's last collision, that can be a moment when
    // the new neighbour's colliding image was more than L/2 away along some axis, and the wrong
    // image is tested (the collision is missed and the spheres pass through each other: found by
    // the independent oracle, tests/physics/engine_oracle_test.cpp). With no record older than
    // its sphere's last cell change, both spheres of a prediction sit at that time in their
    // present, neighbouring cells (4 or more per axis), where the minimum image is the right one.
    advance(i, t_now_);
    grid_.remove(i, p.cell);
    grid_.insert(i, to);
    p.cell = to;
    if (e.partner >= 0 && p_[e.partner].count != e.partner_count && !promote_second(e)) {
      predict_one(k, i);  // the candidates are stale: nothing to build on
    } else {
      Id n = grid_.gather_entering(to, e.face, buf_.data(), kBuf);
      const Id* ids = buf_.data();
      if (n < 0) [[unlikely]]
        ids = collect(grid_.block_entering(to, e.face), n);
      if (n > 0) {  // (the entered cells are often empty in a dilute fluid: nothing to offer)
        BestCandidates b = BestCandidates::of(e);
        scan_one(k, i, ids, n, b);
        b.store(e);
      }
      set_exit_now(i);
    }
    schedule(i);
  }

  // Bring every sphere to local time t, make t the new time origin, wrap the strain if it has
  // reached 1/2, and rebuild the grid, the predictions and the queue.
  template <bool S>
  void rebuild_at(double t, bool wrap) {
    ++stats_.rebuilds;
    const std::size_t n = p_.size();
    for (std::size_t i = 0; i < n; ++i) advance(static_cast<Id>(i), t);
    le_.gamma0 = RebuildSchedule::strain_after(le_, t, wrap);
    if constexpr (kMix) {
      // Diameters at the new time origin; the rate d(d_i)/dt = g d_i(old origin) is kept.
      if (mix_.growth != 0) {
        const double scale = 1.0 + mix_.growth * t;
        for (double& d : mix_.diam) d *= scale;
        mix_.growth /= scale;
      }
    }
    t_base_ += t;
    for (std::size_t i = 0; i < n; ++i) {
      p_[i].t = 0;
      cold_[i].last -= t;
    }
    t_now_ = 0;
    schedule_ = RebuildSchedule::make(le_, acc_.collisions, n, opt_.rebase_every_collisions);
    rebuild_all<S>();
  }

  // All spheres are at t_now (their local times equal it). Bin them (renumbering in cell order if
  // enabled), then predict every sphere from one pass over the neighbouring cell pairs, each
  // pair tested once.
  template <bool S>
  void rebuild_all() {
    const std::size_t n = p_.size();
    const double gamma = le_.strain(t_now_);
    for (std::size_t i = 0; i < n; ++i)
      p_[i].cell = grid_.cell_of(p_[i].position_at(t_now_), gamma);
    if (renumber_) renumber_by_cell();
    grid_.clear();
    // Insert in reverse so each cell's list runs in increasing id.
    for (std::size_t i = n; i-- > 0;) grid_.insert(static_cast<Id>(i), p_[i].cell);
    const PairKernel<S> k = kernel<S>();
    for (std::size_t i = 0; i < n; ++i) {
      EventNode& e = ev_[i];
      e.t_coll = e.t_coll2 = kNever;
      e.partner = e.partner2 = -1;
      e.partner_count = e.partner_count2 = 0;
    }
    if constexpr (kShells) {
      rebuild_shells(k);
      for (std::size_t i = 0; i < n; ++i) set_exit(static_cast<Id>(i));
      reset_queue();
      return;
    }
    // Cell by cell: each sphere against the later members of its own cell and every member of
    // the 13 forward neighbours, so every neighbouring pair is tested once.
    const auto& dims = grid_.dims();
    if (rb_later_.size() < 2 * static_cast<std::size_t>(kBuf)) rb_later_.resize(2 * kBuf);
    for (int cz = 0; cz < dims[2]; ++cz) {
      for (int cy = 0; cy < dims[1]; ++cy) {
        for (int cx = 0; cx < dims[0]; ++cx) {
          const Id c = Grid::pack(cx, cy, cz);
          if (grid_.head(c) == Grid::kNone) continue;
          const std::vector<Id>& ids = rb_later_;
          Id nown = 0;
          const std::size_t nall = gather_own_and_forward(c, nown);
          for (Id a = 0; a < nown; ++a) {
            const Id ia = ids[a];
            BestCandidates ba = BestCandidates::of(ev_[ia]);
            pairs_into(k, p_[ia], ia, ids.data() + a + 1, nall - a - 1, ba);
            ba.store(ev_[ia]);
            stats_.pair_tests += nall - a - 1;
          }
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i) set_exit(static_cast<Id>(i));
    reset_queue();
  }

  // A rebuild's view of cell c, in rb_later_: the cell's own members (nown of them), then the
  // members of its 13 forward neighbours; returns the total. Each neighbouring pair of spheres
  // is then one (own, later) pair of some cell.
  std::size_t gather_own_and_forward(Id c, Id& nown) {
    std::vector<Id>& ids = rb_later_;
    nown = 0;
    for (Id m = grid_.head(c); m != Grid::kNone; m = grid_.next(m)) {
      if (static_cast<std::size_t>(nown) == ids.size()) ids.resize(2 * ids.size());
      ids[nown++] = m;
    }
    std::size_t nall = static_cast<std::size_t>(nown);
    const Id nf = grid_.gather_forward(c, ids.data() + nall, static_cast<Id>(ids.size() - nall));
    if (nf >= 0) return nall + static_cast<std::size_t>(nf);
    // More than fit (only from a heavily overlapping start): block by block.
    for (const auto& blk : grid_.forward_half(c)) {
      Id nb;
      const Id* got = collect(blk, nb);
      if (ids.size() < nall + static_cast<std::size_t>(nb)) ids.resize(2 * (nall + nb));
      std::copy(got, got + nb, ids.begin() + static_cast<std::ptrdiff_t>(nall));
      nall += static_cast<std::size_t>(nb);
    }
    return nall;
  }

  // Neighbour shells: every sphere (all at t_now, binned by position) gets a new shell centred on
  // it; the lists from one pass over the neighbouring cell pairs (each pair once), then every
  // listed pair is tested once.
  template <bool S>
  void rebuild_shells(const PairKernel<S>& k) {
    const std::size_t n = p_.size();
    const double g = le_.strain(t_now_);
    for (std::size_t i = 0; i < n; ++i)
      shells_.set_centre(static_cast<Id>(i), p_[i], g, le_.shear_rate);
    shells_.clear();
    const auto& dims = grid_.dims();
    const std::vector<Id>& ids = rb_later_;
    if (rb_later_.size() < 2 * static_cast<std::size_t>(kBuf)) rb_later_.resize(2 * kBuf);
    for (int cz = 0; cz < dims[2]; ++cz) {
      for (int cy = 0; cy < dims[1]; ++cy) {
        for (int cx = 0; cx < dims[0]; ++cx) {
          const Id c = Grid::pack(cx, cy, cz);
          if (grid_.head(c) == Grid::kNone) continue;
          Id nown = 0;
          const std::size_t nall = gather_own_and_forward(c, nown);
          for (Id a = 0; a < nown; ++a) {
            for (std::size_t b = static_cast<std::size_t>(a) + 1; b < nall; ++b) {
              if (shells_.template pair<S>(ids[a], ids[b])) shells_.link(ids[a], ids[b]);
            }
          }
        }
      }
    }
    // Each listed pair once (the later id from the earlier one's list).
    std::array<Id, NeighbourShells::kCap> later;
    for (std::size_t i = 0; i < n; ++i) {
      const Id ii = static_cast<Id>(i);
      const Id* li = shells_.list(ii);
      std::size_t m = 0;
      for (Id q = 0, nq = shells_.count(ii); q < nq; ++q) {
        later[m] = li[q];
        m += li[q] > ii;
      }
      BestCandidates b = BestCandidates::of(ev_[i]);
      pairs_into(k, p_[i], ii, later.data(), m, b);
      b.store(ev_[i]);
      stats_.pair_tests += m;
    }
  }

  // Neighbour shells: i leaves its shell (or the shell's lifetime ends). i is brought to now, gets
  // a new shell centred on it (its cell the centre's) and a new list, and is predicted in full.
  template <bool S>
  void leave_shell(const PairKernel<S>& k, Id i) {
    ++stats_.crossings;
    advance(i, t_now_);
    Particle& p = p_[i];
    shells_.unlink_all(i);
    shells_.set_centre(i, p, le_.strain(t_now_), le_.shear_rate);
    const Vec3& c = shells_.centre(i);
    const Id to = grid_.cell_of(c, 0.0);  // c is in sheared coordinates already
    if (to != p.cell) {
      grid_.remove(i, p.cell);
      grid_.insert(i, to);
      p.cell = to;
    }
    Id n;
    const Id* ids = collect(grid_.block_around(to), n);
    shells_.template build<S>(i, ids, n);
    predict_one(k, i);
    schedule(i);
  }

  // An image is continued by the engine kind that wrote it: the shells' arrays are there iff
  // the neighbour-shell engine wrote it (the cell engine would not be the run that never
  // stopped, nor can the shell engine be without the shells).
  void check_image_engine(const EngineImage& img, std::size_t n) {
    const bool has = !img.shell_centre.empty() || !img.shell_built.empty();
    if constexpr (kShells) {
      if (!has) {
        throw std::invalid_argument(
            "engine image: written by the cell engine (it has no neighbour shells); continue it "
            "with the cell engine, not the neighbour-shell engine");
      }
      if (img.shell_centre.size() != n || img.shell_built.size() != n) {
        throw std::invalid_argument("engine image: " + std::to_string(n) + " particles but " +
                                    std::to_string(img.shell_centre.size()) +
                                    " shell centres and " + std::to_string(img.shell_built.size()) +
                                    " build times");
      }
      // The lists must be rebuilt with the options they were built with.
      opt_.shell_skin = img.shell_skin;
      opt_.shell_strain_span = img.shell_strain_span;
    } else if (has) {
      throw std::invalid_argument(
          "engine image: written by the neighbour-shell engine; continue it with the "
          "neighbour-shell engine (EventEngine<Rule, SmoothSpheres, true>), not the cell engine");
    }
  }

  // Neighbour shells, from an image: the lists from the restored centres, build times and cells.
  // A pair is listed iff pair(newer, older) holds and the older shell's centre is in the block
  // around the newer one's cell: the test made when the newer shell was built (leave_shell(),
  // rebuild_shells(); the cells of both centres have not changed since, nor has either shell).
  template <bool S>
  void relink_shells() {
    const std::size_t n = p_.size();
    shells_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const Id ii = static_cast<Id>(i);
      Id m;
      const Id* ids = collect(grid_.block_around(p_[i].cell), m);
      for (Id q = 0; q < m; ++q) {
        const Id j = ids[q];
        if (j != ii && shells_.newer(ii, j) && shells_.template pair<S>(ii, j)) shells_.link(ii, j);
      }
    }
  }

  // A checksum of the lists' content: the sum over listed pairs of a hash of the two original
  // ids (independent of the order of the lists and of the internal numbering).
  std::uint64_t shell_checksum() const {
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      const Id ii = static_cast<Id>(i);
      const Id* li = shells_.list(ii);
      const std::uint64_t a = static_cast<std::uint32_t>(order_[i]);
      for (Id q = 0, nq = shells_.count(ii); q < nq; ++q) {
        std::uint64_t x = (a << 32) | static_cast<std::uint32_t>(order_[li[q]]);
        x ^= x >> 30;  // splitmix64's finaliser
        x *= 0xbf58476d1ce4e5b9ull;
        x ^= x >> 27;
        x *= 0x94d049bb133111ebull;
        x ^= x >> 31;
        sum += x;
      }
    }
    return sum;
  }

  std::string check_shells_impl() const {
    const std::size_t n = p_.size();
    const double g = le_.strain(t_now_);
    const double h = shells_.half_skin();
    const double R = opt_.sigma + 2 * h;
    std::vector<std::vector<char>> listed(n, std::vector<char>(n, 0));
    for (std::size_t i = 0; i < n; ++i) {
      const Id* li = shells_.list(static_cast<Id>(i));
      for (Id q = 0; q < shells_.count(static_cast<Id>(i)); ++q) listed[i][li[q]] = 1;
    }
    auto lab = [&](std::size_t i) {  // the centre in the lab frame now
      const Vec3& s = shells_.centre(static_cast<Id>(i));
      return Vec3{s.x + g * s.y, s.y, s.z};
    };
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 d = p_[i].position_at(t_now_) - lab(i), dv;
      minimum_image(d, dv, le_, g, inv_L_);
      if (norm(d) > h * (1 + 1e-9)) {
        return "sphere " + std::to_string(i) + " is " + std::to_string(norm(d)) +
               " from its centre (half skin " + std::to_string(h) + ")";
      }
      for (std::size_t j = 0; j < n; ++j) {
        if (i == j) continue;
        if (listed[i][j] != listed[j][i]) return "lists not symmetric at " + std::to_string(i);
        Vec3 dc = lab(i) - lab(j);
        minimum_image(dc, dv, le_, g, inv_L_);
        if (!listed[i][j] && norm(dc) <= R) {
          return "pair " + std::to_string(i) + "," + std::to_string(j) + " has centres " +
                 std::to_string(norm(dc)) + " apart and is not listed";
        }
      }
    }
    return "";
  }

  // Pairs of the rebuild (a against each of ids), offered to both spheres; most never meet, and
  // only those that do touch the other sphere's record.
  template <bool S>
  void pairs_into(const PairKernel<S>& k, const Particle& pa, Id ia, const Id* ids, std::size_t n,
                  BestCandidates& ba) {
    auto give = [&](double tt, Id ib, const Particle& pb) {
      ba.offer(tt, ib, pb.count);
      BestCandidates bb = BestCandidates::of(ev_[ib]);
      bb.offer(tt, ia, pa.count);
      bb.store(ev_[ib]);
    };
    if constexpr (kMix) {
      for (std::size_t m = 0; m < n; ++m) {
        const double tt = mix_time(k, ia, ids[m]);
        if (tt < kNever) give(tt, ids[m], p_[ids[m]]);
      }
      return;
    }
    std::size_t m = 0;
#if GRANSHEAR_SSE2
    // Two passes as in scan_one().
    const std::size_t n_even = n & ~std::size_t{1};
    const auto [res, hits] = kernel_pairs(k, pa, ids, static_cast<Id>(n_even));
    const Id* hit = hits_.data();
    m = n_even;
    for (Id h = 0; h < hits; ++h) {
      const Id q = hit[h];
      if (res[q] < kNever) give(res[q], ids[q], p_[ids[q]]);
      if (res[q + 1] < kNever) give(res[q + 1], ids[q + 1], p_[ids[q + 1]]);
    }
#endif
    for (; m < n; ++m) {
      const Particle& pb = p_[ids[m]];
      const double tt = k(pa, pb);
      if (tt < kNever) give(tt, ids[m], pb);
    }
  }

  // Permute the internal arrays so that internal ids run in cell order.
  void renumber_by_cell() {
    const std::size_t n = p_.size();
    const std::size_t cells = static_cast<std::size_t>(grid_.slot_count());
    std::vector<Id> start(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[grid_.slot(p_[i].cell) + 1];
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    std::vector<Id> to(n);
    for (std::size_t i = 0; i < n; ++i) to[i] = start[grid_.slot(p_[i].cell)]++;
    permute(p_, to);
    permute(cold_, to);
    if constexpr (kRough) permute(omega_, to);
    if constexpr (kMix) {
      permute(mix_.diam, to);
      permute(mix_.mass, to);
    }
    permute(order_, to);
    for (std::size_t k = 0; k < n; ++k) rank_[order_[k]] = static_cast<Id>(k);
    // Events are recomputed by the caller.
  }
  // v[to[i]] = v[i] for all i, in place, one cycle of the permutation at a time: no second copy
  // of the array (a rebuild of 10^6 spheres would otherwise hold another 64 MB for a moment).
  template <class V>
  static void permute(V& v, const std::vector<Id>& to) {
    const std::size_t n = v.size();
    std::vector<bool> done(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (done[i]) continue;
      auto carry = v[i];  // the element that goes to to[j] next
      for (std::size_t j = i;;) {
        done[j] = true;
        const auto t = static_cast<std::size_t>(to[j]);
        if (t == i) {
          v[i] = carry;
          break;
        }
        std::swap(carry, v[t]);
        j = t;
      }
    }
  }

  // Queue sized from the current predictions: buckets holding ~events_per_bucket events, a year
  // spanning several mean times to the next event.
  void reset_queue() {
    const std::size_t n = p_.size();
    double sum = 0;
    std::size_t finite = 0;
    for (const EventNode& e : ev_) {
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
    queue_.reset(ev_.data(), static_cast<Id>(n), t_now_, width, buckets);
    for (std::size_t i = 0; i < n; ++i) schedule(static_cast<Id>(i));
  }

  Rule rule_;
  [[no_unique_address]] Model model_;
  EngineOptions opt_;
  LeesEdwards le_;
  bool sheared_ = false, renumber_ = false;
  int prefetch_level_ = 0;
  bool avx2_ = false;  // the scans' AVX2 forms (EngineOptions::avx2)
  double inv_L_ = 1, half_L_ = 0.5, sigma2_ = 1;
  double t_now_ = 0, t_base_ = 0;
  HugeVector<Particle> p_;
  HugeVector<EventNode> ev_;
  // What only a collision touches, in one line: image counters and the last collision time.
  struct Cold {
    std::array<std::int32_t, 3> image{0, 0, 0};
    double last = -kNever;  // local clock
  };
  static_assert(sizeof(Cold) == 24);
  HugeVector<Cold> cold_;
  HugeVector<Vec3> omega_;  // angular velocities (rough spheres only; never touched otherwise)
  // Mixtures only: diameters at local time 0 and masses (internal order), species labels
  // (original order), the growth rate on the local clock, the grid's diameter. Other models
  // have an empty member here, so their engine's layout is what it was before mixtures.
  struct MixtureData {
    HugeVector<double> diam, mass;
    std::vector<std::int32_t> species;
    double growth = 0, grid_sigma = 0;
  };
  struct NoMixtureData {};
  [[no_unique_address]] std::conditional_t<kMix, MixtureData, NoMixtureData> mix_;
  std::vector<Id> order_, rank_;  // internal -> original id, original -> internal
  Grid grid_;
  CalendarCore<EventNode> queue_;
  Accumulators acc_;
  EngineStats stats_;
  RebuildSchedule schedule_;
  std::array<Id, kBuf> buf_{};
  std::vector<Id> big_;  // overflow of buf_
  // Kernel results of a scan (two per candidate) and the candidates with a finite one.
  HugeVector<double> res_;
  std::vector<Id> hits_;
  std::vector<Id> rb_later_;  // rebuild scratch
  struct NoShells {
    static const Id* list(Id) { return nullptr; }
  };
  [[no_unique_address]] std::conditional_t<kShells, NeighbourShells, NoShells> shells_;
};

}  // namespace granshear
