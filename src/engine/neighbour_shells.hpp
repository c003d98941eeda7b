#pragma once
// Neighbour shells for dense fluids (EventEngine<Rule, Model, true>; docs/engine.md): each sphere
// has a shell, a ball of radius h = skin / 2 around a centre that moves with the imposed flow,
// and a symmetric list of the spheres whose shells it may meet. Predictions test the list
// instead of the 27-cell neighbourhood; an event "leaves its shell" replaces the cell crossings.
//
// Lees-Edwards. A centre is kept in sheared coordinates s = (x - gamma y, y, z), where it is fixed:
// a point that moves with the flow (dx/dt = a y) has constant s. The Lees-Edwards images are plain
// periodic images in s (the image (x + gamma L, y + L) has the same s_x), so centre separations
// are minimum-imaged in s, per axis, and the cells that hold the centres never change between a
// sphere's rebuilds. In the lab frame the separation of two centres is
//   dc(gamma) = (ds_x + gamma ds_y, ds_y, ds_z),
// which changes with the strain, and the displacement of a sphere from its centre,
//   d(t) = r(t) - c(t) = d0 + (v - a c_y e_x) (t - t0),
// is linear in time (x moves with v_x, the centre with a c_y): leaving the ball is a quadratic.
//
// Exactness (why no collision is missed). Pair (i, j) is listed iff, for some strain gamma in the
// window [g, g + a H] (ordered; g = the strain when the later of the two shells was built, H the
// shell lifetime, span / |a|; cut at |gamma| = 1/2, where the engine's strain wrap rebuilds all
// shells; the window is the point g without shear), |dc(gamma)| <= R with
// R = (sigma + skin)(1 + 1e-9). A shell lives until its sphere leaves the ball or its lifetime H
// ends, whichever is first; then it is rebuilt (new centre, new list, full prediction), and every
// rebuild of the engine (strain wrap, time rebase) rebuilds all shells. Suppose i and j touch at a
// time t while both are inside the shells they had when the pair's membership was last decided.
// Then |r_i - r_j| = sigma with |d_i|, |d_j| <= h, so |dc(gamma(t))| <= sigma + 2h = sigma +
// skin, and gamma(t) lies in the window (t is before the earlier shell's end, at most H after the
// later shell's start): the pair is listed. So every pair that can touch is listed until one of
// the two is rebuilt, and a rebuild tests the pair again. Each prediction of a sphere tests its
// whole list (after a collision, a stale best without a valid second, a shell rebuild), which is
// the cell engine's invariant with "list" for "27 cells". The minimum image a prediction tests is
// the colliding one: at the later record time both spheres are inside their shells, within
// sigma + 2 skin of each other, far below L/2 (the grid has 4 or more cells of width >= R).
// Centres are found through the cell grid built with contact distance R: a listed pair has
// |ds_x| = |dc_x - gamma dc_y| <= R sqrt(1 + gamma^2) with |gamma| <= 1/2 and |ds_y|, |ds_z| <= R,
// so the centres lie in neighbouring cells. The margin 1e-9 covers the round-off of the exit
// times and of the centres (the cell grid takes the same margin for the same reason).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/lees_edwards.hpp"
#include "core/vec.hpp"
#include "engine/huge_page_allocator.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/particle.hpp"

namespace granshear {

class NeighbourShells {
 public:
  using Id = std::int32_t;
  // Room per list. A sphere's listed neighbours have their positions within sigma + 2 skin of it
  // (at most 54 non-overlapping spheres within 2 sigma, the FCC shells at 1, 1.41, 1.73, 2).
  // A row of kCap ints (256 bytes, aligned): the count, then up to kCap - 1 ids; a list of up to
  // 15 neighbours, the usual case, is one cache line with its count.
  static constexpr int kCap = 64;
  static constexpr double kMaxSkin = 0.5;  // in sigma

  void init(std::size_t n, double sigma, double skin, double span, double L) {
    if (!(skin > 0 && skin <= kMaxSkin * sigma)) {
      throw std::invalid_argument("engine: shell_skin = " + std::to_string(skin / sigma) +
                                  " is out of range: allowed (0, 0.5] (in sigma)");
    }
    if (!(span > 0 && span <= 1)) {
      throw std::invalid_argument("engine: shell_strain_span = " + std::to_string(span) +
                                  " is out of range: allowed (0, 1]");
    }
    h_ = 0.5 * skin;
    h2_ = h_ * h_;
    const double R = (sigma + skin) * (1 + 1e-9);
    R2_ = R * R;
    span_ = span;
    L_ = L;
    inv_L_ = 1.0 / L;
    centre_.assign(n, Centre{});
    window_.assign(n, Window{});
    list_.assign(n * kCap, 0);
  }

  // Contact distance of the grid that holds the centres.
  static double grid_distance(double sigma, double skin) { return sigma + skin; }

  const Id* list(Id i) const { return list_.data() + static_cast<std::size_t>(i) * kCap + 1; }
  Id count(Id i) const { return list_[static_cast<std::size_t>(i) * kCap]; }

  // A new shell for sphere i, whose record p is at local time t (strain g, shear rate a): the
  // centre in sheared coordinates and the window of strains its pairs are listed for.
  void set_centre(Id i, const Particle& p, double g, double a) {
    place(i, {p.r.x - g * p.r.y, p.r.y, p.r.z}, p.t, g, a);
  }
  // The shell of sphere i as set_centre() made it at local time t (strain g there), from its
  // centre s (sheared coordinates): what a checkpoint restores (EventEngine(const EngineImage&)).
  void place(Id i, const Vec3& s, double t, double g, double a) {
    Centre& cc = centre_[i];
    cc.s = s;
    Window& c = window_[i];
    c.built = t;
    if (a != 0) {
      const double H = span_ / std::fabs(a);
      cc.expire = t + H;
      // The engine rebuilds every shell when |gamma| reaches 1/2 (the strain wrap), so the
      // window ends there (plus a margin far above the round-off of the wrap time).
      constexpr double kWrap = 0.5 + 1e-9;
      c.g_lo = a > 0 ? g : std::max(g + a * H, -kWrap);
      c.g_hi = a > 0 ? std::min(g + a * H, kWrap) : g;
    } else {
      cc.expire = kNever;
      c.g_lo = c.g_hi = g;
    }
  }
  const Vec3& centre(Id i) const { return centre_[i].s; }
  double built(Id i) const { return window_[i].built; }
  // Whether the shell of i is the newer of the two (the later built; the smaller id of two
  // built at one time, whose windows are then equal): the pair's membership in the lists was
  // decided by pair(i, j) when that shell was built (build(), rebuild of all), and stays so
  // until one of the two is rebuilt.
  bool newer(Id i, Id j) const {
    const double bi = window_[i].built, bj = window_[j].built;
    return bi > bj || (bi == bj && i < j);
  }
  // Hints for the memory system: the row and the centre of sphere i.
  void prefetch(Id i) const {
    __builtin_prefetch(list_.data() + static_cast<std::size_t>(i) * kCap);
    __builtin_prefetch(&centre_[i]);
  }

  // Whether j belongs in the list of i, whose shell is newer (its strain window is used).
  // Sheared: whether the window holds a strain; false: the strain is 0 (the plain periodic cube).
  template <bool Sheared = true>
  [[gnu::always_inline]] bool pair(Id i, Id j) const {
    const Centre& ci = centre_[i];
    const Centre& cj = centre_[j];
    const Window& wi = window_[i];
    double dx = ci.s.x - cj.s.x, dy = ci.s.y - cj.s.y, dz = ci.s.z - cj.s.z;
    dx -= L_ * round_nearest(dx * inv_L_);
    dy -= L_ * round_nearest(dy * inv_L_);
    dz -= L_ * round_nearest(dz * inv_L_);
    double ex = dx;
    if constexpr (Sheared) {
      // min over gamma in [g_lo, g_hi] of (dx + gamma dy)^2: the ends of the window, or 0 if
      // dx + gamma dy changes sign inside it (branch-free).
      const double e_lo = dx + wi.g_lo * dy, e_hi = dx + wi.g_hi * dy;
      const double m = std::min(std::fabs(e_lo), std::fabs(e_hi));
      ex = (e_lo < 0) != (e_hi < 0) ? 0.0 : m;
    }
    return ex * ex + dy * dy + dz * dz <= R2_;
  }

  // The list of i from candidates ids[0, n) (i may be among them), and i added to theirs.
  template <bool Sheared>
  void build(Id i, const Id* ids, Id n) {
    for (Id m = 0; m < n; ++m) __builtin_prefetch(&centre_[ids[m]]);
    Id* li = row(i) + 1;
    Id k = 0;
    for (Id m = 0; m < n; ++m) {
      const Id j = ids[m];
      li[k] = j;
      k += static_cast<Id>(pair<Sheared>(i, j) & (j != i));
      if (k == kCap - 1) [[unlikely]]
        overflow(i);
    }
    row(i)[0] = k;
    for (Id m = 0; m < k; ++m) push(li[m], i);
  }

  // Time (local clock) at which the sphere with record p leaves its shell or the shell ends;
  // g is the strain at p.t, a the shear rate.
  double exit_time(Id i, const Particle& p, double g, double a) const {
    const Centre& c = centre_[i];
    const double expire = c.expire;
    double ux = (p.r.x - g * p.r.y) - c.s.x, uy = p.r.y - c.s.y, uz = p.r.z - c.s.z;
    uy -= L_ * round_nearest(uy * inv_L_);
    ux -= L_ * round_nearest(ux * inv_L_);
    uz -= L_ * round_nearest(uz * inv_L_);
    // Lab-frame displacement from the centre and its (constant) rate of change.
    const double dx = ux + g * uy, dy = uy, dz = uz;
    const double wx = p.v.x - a * (p.r.y - uy), wy = p.v.y, wz = p.v.z;
    const double w2 = wx * wx + wy * wy + wz * wz;
    const double gap = (dx * dx + dy * dy + dz * dz) - h2_;  // <= 0 inside
    double tau;
    if (gap >= 0) {
      tau = 0;  // on or (by round-off) past the boundary: rebuild now
    } else if (w2 == 0) {
      tau = kNever;
    } else {
      const double b = dx * wx + dy * wy + dz * wz;
      const double sq = std::sqrt(b * b - w2 * gap);  // > |b|
      tau = b < 0 ? (sq - b) / w2 : -gap / (b + sq);
    }
    return std::min(p.t + tau, expire);
  }

  // Lists: add the pair (i, j) to both; remove i from all of its neighbours' lists.
  void link(Id i, Id j) {
    push(i, j);
    push(j, i);
  }
  void unlink_all(Id i) {
    const Id* li = list(i);
    const Id n = count(i);
    for (Id m = 0; m < n; ++m) __builtin_prefetch(row(li[m]), 1);  // all misses at once
    for (Id m = 0; m < n; ++m) {
      Id* rj = row(li[m]);
      const Id nj = rj[0];
      Id k = 1;
      for (Id q = 1; q <= nj; ++q) k = rj[q] == i ? q : k;  // (branch-free search)
      rj[k] = rj[nj];
      rj[0] = nj - 1;
    }
    row(i)[0] = 0;
  }
  void clear() {
    for (std::size_t i = 0; i < centre_.size(); ++i) list_[i * kCap] = 0;
  }

  double mean_count() const {
    double s = 0;
    for (std::size_t i = 0; i < centre_.size(); ++i) s += list_[i * kCap];
    return centre_.empty() ? 0 : s / static_cast<double>(centre_.size());
  }
  std::size_t bytes() const {
    return centre_.capacity() * sizeof(Centre) + window_.capacity() * sizeof(Window) +
           list_.capacity() * sizeof(Id);
  }
  double half_skin() const { return h_; }

 private:
  // What every prediction of the sphere (its exit) and every list build near it (the centre)
  // reads, in 32 bytes; the strain window only its own list builds read.
  struct alignas(32) Centre {
    Vec3 s;                  // sheared coordinates (constant between rebuilds)
    double expire = kNever;  // local clock: the end of the shell's lifetime
  };
  struct Window {
    double g_lo = 0, g_hi = 0;  // the strains its pairs are listed for
    double built = 0;           // local clock: when the shell was built
  };

  Id* row(Id i) { return list_.data() + static_cast<std::size_t>(i) * kCap; }
  void push(Id i, Id j) {
    Id* r = row(i);
    if (r[0] == kCap - 1) [[unlikely]]
      overflow(i);
    r[++r[0]] = j;
  }
  [[noreturn]] static void overflow(Id i) {
    throw std::runtime_error("engine: neighbour shells: sphere " + std::to_string(i) +
                             " has more than " + std::to_string(kCap - 1) +
                             " neighbours in its shell (overlapping spheres?)");
  }

  double h_ = 0, h2_ = 0, R2_ = 1, span_ = 0.1, L_ = 1, inv_L_ = 1;
  HugeVector<Centre> centre_;
  HugeVector<Window> window_;
  HugeVector<Id> list_;
};

}  // namespace granshear
