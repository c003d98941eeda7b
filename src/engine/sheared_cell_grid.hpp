#pragma once
// Cell grid in sheared coordinates s = (x - gamma(t) y, y, z) (Donev, Torquato & Stillinger,
// J. Comput. Phys. 202, 737 (2005)). The cells follow the imposed flow, so streaming does not
// cause cell crossings, and the Lees-Edwards images are plain periodic images of the grid. The
// price: a pair in contact has |ds_x| <= sigma sqrt(1 + gamma^2), so cells are that wide in x
// for |gamma| <= 1/2; the engine re-bins everything when gamma wraps (once per unit strain).
//
// Membership is an intrusive doubly-linked list per cell (O(1) moves).
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/crossing_time.hpp"

namespace granshear {

class ShearedCellGrid {
 public:
  using Id = std::int32_t;
  static constexpr Id kNone = -1;
  static constexpr double kMaxStrain = 0.5;  // |gamma| between re-binnings

  void init(double L, bool sheared, double sigma, Id n_particles) {
    L_ = L;
    inv_L_ = 1.0 / L;
    const double slack = 1.0 + 1e-9;  // contact distance plus round-off
    const double min_w[3] = {sigma * slack * (sheared ? std::sqrt(1 + kMaxStrain * kMaxStrain) : 1.0),
                             sigma * slack, sigma * slack};
    for (int a = 0; a < 3; ++a) {
      n_[a] = static_cast<int>(std::floor(L / min_w[a]));
      if (n_[a] < 4) {
        throw std::invalid_argument(
            "box side L = " + std::to_string(L) + " is too small for the cell grid: need L >= " +
            std::to_string(4 * min_w[a]) + " (4 cells of at least " + std::to_string(min_w[a]) +
            " sigma); use more particles or a lower density");
      }
      w_[a] = L / n_[a];
      inv_w_[a] = 1.0 / w_[a];
    }
    head_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], kNone);
    next_.assign(n_particles, kNone);
    prev_.assign(n_particles, kNone);
  }

  Id cell_count() const { return static_cast<Id>(head_.size()); }
  const std::array<int, 3>& dims() const { return n_; }
  const std::array<double, 3>& widths() const { return w_; }
  std::size_t bytes() const { return (head_.size() + next_.size() + prev_.size()) * sizeof(Id); }

  Id index(int ix, int iy, int iz) const { return (iz * n_[1] + iy) * n_[0] + ix; }
  std::array<int, 3> coords(Id c) const {
    return {static_cast<int>(c % n_[0]), static_cast<int>((c / n_[0]) % n_[1]),
            static_cast<int>(c / (n_[0] * n_[1]))};
  }

  // Cell of a point (unwrapped positions are fine: s_x is invariant mod L under a LE wrap).
  Id cell_of(const Vec3& r, double gamma) const {
    const double s[3] = {r.x - gamma * r.y, r.y, r.z};
    int i[3];
    for (int a = 0; a < 3; ++a) {
      const double u = s[a] * inv_L_ + 0.5;
      double frac = u - std::floor(u);  // in [0, 1]
      int k = static_cast<int>(frac * n_[a]);
      i[a] = k >= n_[a] ? n_[a] - 1 : (k < 0 ? 0 : k);
    }
    return index(i[0], i[1], i[2]);
  }

  // Time until a particle at r (now, strain gamma) with velocity v leaves cell c, and which face:
  // face = 2 * axis + (side > 0). Along x the sheared coordinate moves on a parabola:
  // s_x(tau) = s_x + (v_x - a y - gamma v_y) tau - a v_y tau^2.
  struct CellExit {
    double dt;
    int face;
  };
  CellExit exit(Id c, const Vec3& r, const Vec3& v, double gamma, double shear_rate) const {
    const auto ic = coords(c);
    const double s[3] = {r.x - gamma * r.y, r.y, r.z};
    const double b[3] = {v.x - shear_rate * r.y - gamma * v.y, v.y, v.z};
    const double q[3] = {-shear_rate * v.y, 0.0, 0.0};
    CellExit best{kNever, 0};
    for (int a = 0; a < 3; ++a) {
      const double lo = -0.5 * L_ + ic[a] * w_[a];
      const double centre = lo + 0.5 * w_[a];
      const double s0 = s[a] - L_ * round_nearest((s[a] - centre) * inv_L_);
      const Exit e = interval_exit(s0, b[a], q[a], lo, lo + w_[a]);
      if (e.dt < best.dt) best = {e.dt, 2 * a + (e.side > 0 ? 1 : 0)};
    }
    return best;
  }

  Id neighbour(Id c, int face) const {
    auto ic = coords(c);
    const int a = face / 2;
    ic[a] = wrap(ic[a] + ((face & 1) ? 1 : -1), n_[a]);
    return index(ic[0], ic[1], ic[2]);
  }

  void insert(Id id, Id c) {
    prev_[id] = kNone;
    next_[id] = head_[c];
    if (head_[c] != kNone) prev_[head_[c]] = id;
    head_[c] = id;
  }
  void remove(Id id, Id c) {
    if (prev_[id] != kNone) {
      next_[prev_[id]] = next_[id];
    } else {
      head_[c] = next_[id];
    }
    if (next_[id] != kNone) prev_[next_[id]] = prev_[id];
  }
  void clear() { std::fill(head_.begin(), head_.end(), kNone); }

  // Visit every particle in the 27 cells around c (c included).
  template <class F>
  void for_each_near(Id c, F&& f) const {
    const auto ic = coords(c);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = wrap(ic[2] + dz, n_[2]);
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = wrap(ic[1] + dy, n_[1]);
        const Id row = (z * n_[1] + y) * n_[0];
        for (int dx = -1; dx <= 1; ++dx) {
          for (Id j = head_[row + wrap(ic[0] + dx, n_[0])]; j != kNone; j = next_[j]) f(j);
        }
      }
    }
  }

  // Visit the particles in the 9 cells that entered the neighbourhood when a particle moved into
  // cell c through `face` (the far layer of c's 27-cell block in that direction).
  template <class F>
  void for_each_entering(Id c, int face, F&& f) const {
    const auto ic = coords(c);
    const int a = face / 2;
    const int dir = (face & 1) ? 1 : -1;
    const int u = a == 0 ? 1 : 0, w = a == 2 ? 1 : 2;  // the two other axes
    int k[3];
    k[a] = wrap(ic[a] + dir, n_[a]);
    for (int du = -1; du <= 1; ++du) {
      k[u] = wrap(ic[u] + du, n_[u]);
      for (int dw = -1; dw <= 1; ++dw) {
        k[w] = wrap(ic[w] + dw, n_[w]);
        for (Id j = head_[index(k[0], k[1], k[2])]; j != kNone; j = next_[j]) f(j);
      }
    }
  }

 private:
  static int wrap(int i, int n) { return i < 0 ? i + n : (i >= n ? i - n : i); }

  double L_ = 1, inv_L_ = 1;
  std::array<int, 3> n_{};
  std::array<double, 3> w_{}, inv_w_{};
  std::vector<Id> head_, next_, prev_;
};

}  // namespace granshear
