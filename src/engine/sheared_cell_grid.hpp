#pragma once
// Cell grid in sheared coordinates s = (x - gamma(t) y, y, z) (Donev, Torquato & Stillinger,
// J. Comput. Phys. 202, 737 (2005)). The cells follow the imposed flow, so streaming does not
// cause cell crossings, and the Lees-Edwards images are plain periodic images of the grid. The
// price: a pair in contact has |ds_x| <= sigma sqrt(1 + gamma^2), so cells are that wide in x
// for |gamma| <= 1/2; the engine re-bins everything when gamma wraps (once per unit strain).
//
// Storage, chosen for the scans (a dilute fluid has ~0.3 spheres per cell, a dense one ~1):
// - A cell is named by its packed coordinates (10 bits per axis), so neighbours and exits need
//   no integer division.
// - Membership is an intrusive singly-linked list per cell (removal walks a few links at most).
// - Scans gather the member ids of a block of cells into a buffer (no work between the dependent
//   loads), so the pair tests that follow can overlap their record loads.
//
// Dimension (a compile-time parameter; ShearedCellGrid is the 3-D grid): in d = 2 (hard disks,
// docs/two-dimensions.md) every z is 0 exactly and the grid has no z axis: one z layer, 3 x 3
// neighbourhoods, 3 x 4 and 4 x 4 union blocks, 4 forward neighbours; a z velocity is 0, so no
// z face is ever crossed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/crossing_time.hpp"
#include "engine/huge_page_allocator.hpp"
#include "engine/simd.hpp"

namespace granshear {

template <int Dim = 3>
class ShearedCellGridD {
  static_assert(Dim == 2 || Dim == 3, "the cell grid is 2- or 3-dimensional");

 public:
  using Id = std::int32_t;
  static constexpr Id kNone = -1;
  static constexpr double kMaxStrain = 0.5;  // |gamma| between re-binnings
  static constexpr int kBits = 10;           // per axis in a cell name
  static constexpr int kMaxCells = 1 << kBits;
  // Cells per tile along each axis (powers of two, 16 in all: one 64-byte line of heads).
  static constexpr int kTileLog[3] = {2, Dim == 2 ? 2 : 1, Dim == 2 ? 0 : 1};
  static constexpr int kTile[3] = {1 << kTileLog[0], 1 << kTileLog[1], 1 << kTileLog[2]};
  static constexpr int kTileLog3 = kTileLog[0] + kTileLog[1] + kTileLog[2];
  static constexpr std::size_t kTileCells = std::size_t{1} << kTileLog3;
  // Spheres (d = 3) per cell at least, on average. Measured (N = 13500, elastic, cells of sigma
  // against wider ones, BENCHMARKS.md): at n sigma^3 = 0.05 cells of 1.6 sigma run 1.17x, at 0.1
  // cells of 1.3 sigma 1.06x; at 0.15 cells of sigma and of 1.12 sigma (this floor) are equally
  // fast (within 1 %), and from n = 0.2 up the floor leaves cells of sigma alone. Disks keep
  // cells of sigma (not measured in 2-D).
  static constexpr double kMinOccupancy = 0.2;

  void init(double L, bool sheared, double sigma, Id n_particles) {
    L_ = L;
    inv_L_ = 1.0 / L;
    sheared_ = sheared;
    const double slack = 1.0 + 1e-9;  // contact distance plus round-off
    const double min_w[3] = {
        sigma * slack * (sheared ? std::sqrt(1 + kMaxStrain * kMaxStrain) : 1.0), sigma * slack,
        sigma * slack};
    for (int a = 0; a < 3; ++a) {
      if (Dim == 2 && a == 2) {  // no z axis: one layer holding z = 0
        n_[a] = 1;
        w_[a] = L;
        lo_[a] = -0.5 * L;
        continue;
      }
      const double cells = std::floor(L / min_w[a]);
      if (cells < 4) {
        throw std::invalid_argument(
            "box side L = " + std::to_string(L) + " is too small for the cell grid: need L >= " +
            std::to_string(4 * min_w[a]) + " (4 cells of at least " + std::to_string(min_w[a]) +
            " sigma); use more particles or a lower density");
      }
      // Dilute spheres: no more cells than keep kMinOccupancy spheres in one on average (never
      // fewer than 4). Wider cells are always correct; in a dilute fluid they trade a few more
      // pair tests for fewer cell crossings.
      const double cells_used =
          Dim == 3
              ? std::max(std::min(cells, std::floor(std::cbrt(n_particles / kMinOccupancy))), 4.0)
              : cells;
      // Larger boxes just get wider cells (correct, a little slower).
      n_[a] = cells_used > kMaxCells - 1 ? kMaxCells - 1 : static_cast<int>(cells_used);
      w_[a] = L / n_[a];
      lo_[a] = -0.5 * L;
    }
    // Tiles of kTile[0] x kTile[1] x kTile[2] cells, one cache line of heads each, in row-major
    // order; the grid is padded to whole tiles (the padding cells stay empty).
    const std::size_t tx = (n_[0] + kTile[0] - 1) / kTile[0];
    const std::size_t ty = (n_[1] + kTile[1] - 1) / kTile[1];
    const std::size_t tz = (n_[2] + kTile[2] - 1) / kTile[2];
    const std::size_t stride[3] = {kTileCells, kTileCells * tx, kTileCells * tx * ty};
    int low_shift = 0;  // log2 of the cells of a tile's lower axes
    for (int a = 0; a < 3; ++a) {
      // off_[a][k + kPad]: the slot offset of coordinate k (any k in [-kPad, n + kPad), wrapped).
      off_[a].assign(static_cast<std::size_t>(n_[a] + 2 * kPad), 0);
      for (int k = -kPad; k < n_[a] + kPad; ++k) {
        const int w = ((k % n_[a]) + n_[a]) % n_[a];
        off_[a][static_cast<std::size_t>(k + kPad)] =
            static_cast<std::int32_t>(static_cast<std::size_t>(w >> kTileLog[a]) * stride[a] +
                                      (static_cast<std::size_t>(w & (kTile[a] - 1)) << low_shift));
      }
      low_shift += kTileLog[a];
    }
    head_.assign(kTileCells * tx * ty * tz, kNone);
    link_.assign(static_cast<std::size_t>(n_particles) + 1, kNone);
    // Mean occupancy of a cell: above ~0.5 cells of three are common enough for a third slot.
    dense_ = static_cast<double>(n_particles) / (static_cast<double>(n_[0]) * n_[1] * n_[2]) > 0.5;
  }

  // The number of slots (cells and the padding of the last tiles): slot(c) < slot_count().
  Id slot_count() const { return static_cast<Id>(head_.size()); }
  const std::array<int, 3>& dims() const { return n_; }
  const std::array<double, 3>& widths() const { return w_; }
  std::size_t bytes() const {
    return head_.capacity() * sizeof(Id) + link_.capacity() * sizeof(Id);
  }

  // Cell names (packed coordinates) and their slots in [0, slot_count()). The heads are stored
  // by tiles of cells (kTile: 4 x 2 x 2 for spheres, 4 x 4 for disks), one 64-byte line each,
  // so that a 3 x 3 x 3 block's heads lie in ~6 lines instead of the ~10 of a row-major layout
  // (9 rows); a slot is a sum of one offset per axis (x_offset + y_offset + z_offset).
  static Id pack(int ix, int iy, int iz) { return ix | (iy << kBits) | (iz << (2 * kBits)); }
  static std::array<int, 3> coords(Id c) {
    constexpr Id m = kMaxCells - 1;
    return {c & m, (c >> kBits) & m, c >> (2 * kBits)};
  }
  Id slot(Id c) const {
    const auto ic = coords(c);
    return static_cast<Id>(x_offset(ic[0]) + y_offset(ic[1]) + z_offset(ic[2]));
  }
  // The per-axis parts of a slot, from small tables (a few kB, in cache): coordinates in
  // [-kPad, n + kPad), wrapped by the table.
  std::ptrdiff_t x_offset(int x) const { return off_[0][static_cast<std::size_t>(x + kPad)]; }
  std::ptrdiff_t y_offset(int y) const { return off_[1][static_cast<std::size_t>(y + kPad)]; }
  std::ptrdiff_t z_offset(int z) const { return off_[2][static_cast<std::size_t>(z + kPad)]; }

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
    return pack(i[0], i[1], i[2]);
  }

  // Time until a particle at r (now, strain gamma) with velocity v leaves cell c, and which face:
  // face = 2 * axis + (side > 0). Along x the sheared coordinate moves on a parabola:
  // s_x(tau) = s_x + (v_x - a y - gamma v_y) tau - a v_y tau^2; the other axes are linear.
  struct CellExit {
    double dt;
    int face;
  };
  CellExit exit(Id c, const Vec3& r, const Vec3& v, double gamma, double shear_rate) const {
    return shear_rate != 0 ? exit_of<true>(c, r, v, gamma, shear_rate)
                           : exit_of<false>(c, r, v, gamma, shear_rate);
  }
  // The same; Curved says whether the sheared x coordinate moves on a parabola (shear_rate != 0).
  // Two of the linear axes run as the two lanes of one SSE2 computation (x and y without shear,
  // y and z with it): each lane performs exactly the operations of linear_exit(), so the result
  // is bit for bit exit_reference() (checked in tests/unit/engine_cell_grid_test.cpp).
  template <bool Curved>
  CellExit exit_of(Id c, const Vec3& r, const Vec3& v, double gamma, double shear_rate) const {
#if GRANSHEAR_SSE2
    const auto ic = coords(c);
    CellExit best{kNever, 0};
    const double sx = r.x - gamma * r.y;
    const double bx = v.x - shear_rate * r.y - gamma * v.y;
    if constexpr (Curved) {
      const double lo = lo_[0] + ic[0] * w_[0];
      const double s0 = sx - L_ * round_nearest((sx - (lo + 0.5 * w_[0])) * inv_L_);
      const Exit e = interval_exit(s0, bx, -shear_rate * v.y, lo, lo + w_[0]);
      best = {e.dt, e.side > 0 ? 1 : 0};
      int up;
      const __m128d dt =
          linear_dt2(_mm_set_pd(r.z, r.y), _mm_set_pd(v.z, v.y), 1, ic[1], ic[2], up);
      keep_earlier(best, _mm_cvtsd_f64(dt), 2 + (up & 1));
      keep_earlier(best, _mm_cvtsd_f64(_mm_unpackhi_pd(dt, dt)), 4 + (up >> 1));
    } else {
      int up;
      const __m128d dt = linear_dt2(_mm_set_pd(r.y, sx), _mm_set_pd(v.y, bx), 0, ic[0], ic[1], up);
      keep_earlier(best, _mm_cvtsd_f64(dt), up & 1);
      keep_earlier(best, _mm_cvtsd_f64(_mm_unpackhi_pd(dt, dt)), 2 + (up >> 1));
      if constexpr (Dim == 3) linear_exit(2, r.z, v.z, ic[2], best);
    }
    return best;
#else
    return exit_reference<Curved>(c, r, v, gamma, shear_rate);
#endif
  }

  // exit_of() one axis at a time (the definition; kept for the tests).
  template <bool Curved>
  CellExit exit_reference(Id c, const Vec3& r, const Vec3& v, double gamma,
                          double shear_rate) const {
    const auto ic = coords(c);
    CellExit best{kNever, 0};
    const double sx = r.x - gamma * r.y;
    const double bx = v.x - shear_rate * r.y - gamma * v.y;
    if constexpr (Curved) {
      const double lo = lo_[0] + ic[0] * w_[0];
      const double s0 = sx - L_ * round_nearest((sx - (lo + 0.5 * w_[0])) * inv_L_);
      const Exit e = interval_exit(s0, bx, -shear_rate * v.y, lo, lo + w_[0]);
      best = {e.dt, e.side > 0 ? 1 : 0};
    } else {
      linear_exit(0, sx, bx, ic[0], best);
    }
    linear_exit(1, r.y, v.y, ic[1], best);
    if constexpr (Dim == 3) linear_exit(2, r.z, v.z, ic[2], best);
    return best;
  }

  Id neighbour(Id c, int face) const {
    auto ic = coords(c);
    const int a = face / 2;
    ic[a] = wrap(ic[a] + ((face & 1) ? 1 : -1), n_[a]);
    return pack(ic[0], ic[1], ic[2]);
  }

  void insert(Id id, Id c) {
    Id& h = head_[slot(c)];
    next_ref(id) = h;
    h = id;
  }
  void remove(Id id, Id c) {
    Id* link = &head_[slot(c)];
    while (*link != id) link = &next_ref(*link);
    *link = next_of(id);
  }
  void clear() {
    std::fill(head_.begin(), head_.end(), kNone);
  }
  Id head(Id c) const {
    return head_[slot(c)];
  }
  Id next(Id id) const {
    return next_of(id);
  }

  // A block of cells: nx consecutive x coordinates from x0 (unwrapped, >= -n), and lists of
  // wrapped y and z coordinates.
  struct Block {
    int x0, nx, ny, nz;
    int y[4], z[4];
  };
  // The 27 cells around c.
  Block block_around(Id c) const {
    const auto ic = coords(c);
    Block b;
    b.x0 = ic[0] - 1;
    b.nx = b.ny = b.nz = 3;
    for (int k = 0; k < 3; ++k) {
      b.y[k] = wrap(ic[1] + k - 1, n_[1]);
      b.z[k] = wrap(ic[2] + k - 1, n_[2]);
    }
    if constexpr (Dim == 2) {  // the 9 cells around c
      b.nz = 1;
      b.z[0] = 0;
    }
    return b;
  }
  // The 9 cells that entered the neighbourhood when a particle moved into c through `face`
  // (the far layer of c's 27-cell block in that direction).
  Block block_entering(Id c, int face) const {
    Block b = block_around(c);
    const int a = face / 2;
    const int k = (face & 1) ? 2 : 0;
    if (a == 0) {
      b.x0 += k;
      b.nx = 1;
    } else if (a == 1) {
      b.y[0] = b.y[k];
      b.ny = 1;
    } else {
      b.z[0] = b.z[k];
      b.nz = 1;
    }
    return b;
  }
  // The "forward" half of the 26 neighbours of c, as three blocks: the 9 cells above in z, the 3
  // ahead in y at the same z, the one ahead in x. Every pair of neighbouring cells is a cell and
  // one of its forward neighbours exactly once.
  std::array<Block, 3> forward_half(Id c) const {
    const Block a = block_around(c);
    std::array<Block, 3> f{a, a, a};
    f[0].z[0] = a.z[2];
    f[0].nz = 1;
    f[1].z[0] = a.z[1];
    f[1].nz = 1;
    f[1].y[0] = a.y[2];
    f[1].ny = 1;
    f[2] = f[1];
    f[2].y[0] = a.y[1];
    f[2].x0 = a.x0 + 2;
    f[2].nx = 1;
    if constexpr (Dim == 2) f[0].nz = 0;  // no layer above: the 4 forward neighbours
    return f;
  }

  // The members of the 13 forward neighbours of c (forward_half(c)), in the order of
  // forward_half()'s blocks and, within a cell, of its list: the 3 x 3 cells of the layer above
  // in z (rows y - 1, y, y + 1), the 3 cells ahead in y, the cell ahead in x. The same members
  // in the same order as gathering the three blocks one after the other, in one branch-free
  // pass (the rebuild calls it for every occupied cell). Returns -1 if there are more than cap.
  Id gather_forward(Id c, Id* out, Id cap) const {
    if (cap < 3 * 13) return -1;
    return dense_ ? gather_forward_of<3>(c, out, cap) : gather_forward_of<1>(c, out, cap);
  }

  // The members of block_entering(c, face) (the 9 cells a sphere entering c through face can now
  // touch), in the same order as gather(block_entering(c, face)), without the jump on the block
  // shape (which axis a sphere leaves by is a coin toss for the branch predictor): the cells'
  // slots come from tables indexed by the axis. Returns -1 if there are more than cap.
  Id gather_entering(Id c, int face, Id* out, Id cap) const {
    if (cap < 3 * 9) return -1;
    return dense_ ? gather_entering_of<3>(c, face, out, cap)
                  : gather_entering_of<1>(c, face, out, cap);
  }

  // The union of the blocks around two cells that are equal or adjacent along every axis;
  // false if they are not.
  bool block_union(Id c1, Id c2, Block& b) const {
    const auto i1 = coords(c1), i2 = coords(c2);
    int lo[3], cnt[3];
    for (int a = 0; a < 3; ++a) {
      int d = i2[a] - i1[a];
      if (d > 1) d -= n_[a];
      if (d < -1) d += n_[a];
      if (d > 1 || d < -1) return false;
      lo[a] = i1[a] + (d < 0 ? d : 0) - 1;
      cnt[a] = d == 0 ? 3 : 4;
    }
    b.x0 = lo[0];
    b.nx = cnt[0];
    b.ny = cnt[1];
    b.nz = cnt[2];
    for (int k = 0; k < cnt[1]; ++k) b.y[k] = wrap(lo[1] + k, n_[1]);
    for (int k = 0; k < cnt[2]; ++k) b.z[k] = wrap(lo[2] + k, n_[2]);
    if constexpr (Dim == 2) {
      b.nz = 1;
      b.z[0] = 0;
    }
    return true;
  }

  // Write the members of every cell of the block to out[0, cap); returns their number, or -1
  // if there are more than cap (only possible from a heavily overlapping start).
  // Branch-free for cells of up to one (dilute grids: 97 % of the cells at n = 0.25) or three
  // (dense grids) members; the rest are appended by a short, rarely taken loop. Every cell costs
  // a few loads from lines that are mostly in cache. The loops are unrolled for each block shape.
  // (Two branch-free slots for dilute grids were measured too: 5 % more instructions, and
  // 13-20 % slower at N = 256000.)
  Id gather(const Block& b, Id* out, Id cap) const {
    if (cap < 3 * 64) return gather_checked(b, out, cap);
    const int shape = (b.nx - 1) * 16 + (b.ny - 1) * 4 + (b.nz - 1);
    if constexpr (Dim == 2) {
      return dense_ ? gather_shape_2d<3>(shape, b, out, cap)
                    : gather_shape_2d<1>(shape, b, out, cap);
    }
    return dense_ ? gather_shape<3>(shape, b, out, cap) : gather_shape<1>(shape, b, out, cap);
  }

  template <int M>
  Id gather_shape(int shape, const Block& b, Id* out, Id cap) const {
    switch (shape) {
      case 2 * 16 + 2 * 4 + 2:
        return gather_of<M, 3, 3, 3>(b, out, cap);
      case 2 * 16 + 2 * 4 + 3:
        return gather_of<M, 3, 3, 4>(b, out, cap);
      case 2 * 16 + 3 * 4 + 2:
        return gather_of<M, 3, 4, 3>(b, out, cap);
      case 2 * 16 + 3 * 4 + 3:
        return gather_of<M, 3, 4, 4>(b, out, cap);
      case 3 * 16 + 2 * 4 + 2:
        return gather_of<M, 4, 3, 3>(b, out, cap);
      case 3 * 16 + 2 * 4 + 3:
        return gather_of<M, 4, 3, 4>(b, out, cap);
      case 3 * 16 + 3 * 4 + 2:
        return gather_of<M, 4, 4, 3>(b, out, cap);
      case 3 * 16 + 3 * 4 + 3:
        return gather_of<M, 4, 4, 4>(b, out, cap);
      case 0 * 16 + 2 * 4 + 2:
        return gather_of<M, 1, 3, 3>(b, out, cap);
      case 2 * 16 + 0 * 4 + 2:
        return gather_of<M, 3, 1, 3>(b, out, cap);
      case 2 * 16 + 2 * 4 + 0:
        return gather_of<M, 3, 3, 1>(b, out, cap);
      case 2 * 16 + 0 * 4 + 0:
        return gather_of<M, 3, 1, 1>(b, out, cap);
      case 0:
        return gather_of<M, 1, 1, 1>(b, out, cap);
      default:
        return gather_checked(b, out, cap);
    }
  }

  // The block shapes of d = 2 (one z layer).
  template <int M>
  Id gather_shape_2d(int shape, const Block& b, Id* out, Id cap) const {
    switch (shape) {
      case 2 * 16 + 2 * 4:
        return gather_of<M, 3, 3, 1>(b, out, cap);
      case 2 * 16 + 3 * 4:
        return gather_of<M, 3, 4, 1>(b, out, cap);
      case 3 * 16 + 2 * 4:
        return gather_of<M, 4, 3, 1>(b, out, cap);
      case 3 * 16 + 3 * 4:
        return gather_of<M, 4, 4, 1>(b, out, cap);
      case 0 * 16 + 2 * 4:
        return gather_of<M, 1, 3, 1>(b, out, cap);
      case 2 * 16 + 0 * 4:
        return gather_of<M, 3, 1, 1>(b, out, cap);
      case 0:
        return gather_of<M, 1, 1, 1>(b, out, cap);
      default:
        return gather_checked(b, out, cap);
    }
  }

  // M member slots per cell.
  template <int M, int NX, int NY, int NZ>
  Id gather_of(const Block& b, Id* out, Id cap) const {
    static_assert(M * NX * NY * NZ <= 3 * 64);
    const Id* nxt = link_.data() + 1;  // nxt[kNone] == kNone
    std::ptrdiff_t k = 0;
    std::ptrdiff_t xs[NX];
#pragma GCC unroll 4
    for (int m = 0; m < NX; ++m) xs[m] = x_offset(b.x0 + m);
#pragma GCC unroll 4
    for (int iz = 0; iz < NZ; ++iz) {
#pragma GCC unroll 4
      for (int iy = 0; iy < NY; ++iy) {
        const Id* heads = head_.data() + z_offset(b.z[iz]) + y_offset(b.y[iy]);
#pragma GCC unroll 4
        for (int ix = 0; ix < NX; ++ix) {
          Id j = heads[xs[ix]];
#pragma GCC unroll 3
          for (int m = 0; m < M; ++m) {
            out[k] = j;
            k += j >= 0;
            j = nxt[j];
          }
          if (j >= 0) [[unlikely]] {
            // More members than slots (rare): take them one by one, within the buffer.
            do {
              // The slots write without a test, so stop where they cannot pass cap.
              if (k >= cap - M * NX * NY * NZ) return gather_checked(b, out, cap);
              out[k++] = j;
              j = nxt[j];
            } while (j >= 0);
          }
        }
      }
    }
    return static_cast<Id>(k);
  }

  template <int M>
  Id gather_forward_of(Id c, Id* out, Id cap) const {
    const auto ic = coords(c);
    const Id* nxt = link_.data() + 1;  // nxt[kNone] == kNone
    const std::ptrdiff_t xs[3] = {x_offset(ic[0] - 1), x_offset(ic[0]), x_offset(ic[0] + 1)};
    const std::ptrdiff_t y[3] = {y_offset(ic[1] - 1), y_offset(ic[1]), y_offset(ic[1] + 1)};
    const std::ptrdiff_t zu = z_offset(ic[2] + 1), z0 = z_offset(ic[2]);
    const std::ptrdiff_t row[5] = {zu + y[0], zu + y[1], zu + y[2], z0 + y[2], z0 + y[1]};
    std::ptrdiff_t k = 0;
    // The slots (at most 13 M writes) never test the bound; the rest stops short enough of cap.
    const std::ptrdiff_t lim = static_cast<std::ptrdiff_t>(cap) - 13 * M;
    auto take = [&](Id j) {
#pragma GCC unroll 3
      for (int m = 0; m < M; ++m) {
        out[k] = j;
        k += j >= 0;
        j = nxt[j];
      }
      if (j >= 0) [[unlikely]] {
        do {
          if (k >= lim) return false;
          out[k++] = j;
          j = nxt[j];
        } while (j >= 0);
      }
      return true;
    };
    // d = 2: no layer above in z, only the 3 cells ahead in y and the one ahead in x.
    constexpr int first_row = Dim == 2 ? 3 : 0;
#pragma GCC unroll 4
    for (int r = first_row; r < 4; ++r) {
      const Id* heads = head_.data() + row[r];
#pragma GCC unroll 3
      for (int ix = 0; ix < 3; ++ix) {
        if (!take(heads[xs[ix]])) return -1;
      }
    }
    if (!take(head_[static_cast<std::size_t>(row[4] + xs[2])])) return -1;
    return static_cast<Id>(k);
  }

  template <int M>
  Id gather_entering_of(Id c, int face, Id* out, Id cap) const {
    const auto ic = coords(c);
    const Id* nxt = link_.data() + 1;  // nxt[kNone] == kNone
    // off[a][k]: the slot offset of coordinate ic[a] + k - 1 (wrapped) along axis a.
    std::ptrdiff_t off[3][3];
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      off[0][k] = x_offset(ic[0] + k - 1);
      off[1][k] = y_offset(ic[1] + k - 1);
      off[2][k] = z_offset(ic[2] + k - 1);
    }
    // The entered layer along axis a; the other two axes run as in gather_of() (higher outer).
    // In d = 2 the face is an x or y face, the higher other axis z, of which only the middle
    // (the one layer) is taken.
    constexpr int i_first = Dim == 2 ? 1 : 0, i_end = Dim == 2 ? 2 : 3;
    const int a = face >> 1;
    const int lo = a == 0 ? 1 : 0, hi = a == 2 ? 1 : 2;
    const std::ptrdiff_t base = off[a][(face & 1) ? 2 : 0];
    std::ptrdiff_t k = 0;
    const std::ptrdiff_t lim =
        static_cast<std::ptrdiff_t>(cap) - 9 * M;  // as in gather_forward_of()
#pragma GCC unroll 3
    for (int i = i_first; i < i_end; ++i) {
#pragma GCC unroll 3
      for (int j = 0; j < 3; ++j) {
        Id m = head_[static_cast<std::size_t>(base + off[hi][i] + off[lo][j])];
#pragma GCC unroll 3
        for (int s = 0; s < M; ++s) {
          out[k] = m;
          k += m >= 0;
          m = nxt[m];
        }
        if (m >= 0) [[unlikely]] {
          do {
            if (k >= lim) return -1;
            out[k++] = m;
            m = nxt[m];
          } while (m >= 0);
        }
      }
    }
    return static_cast<Id>(k);
  }

  // Ask for the head lines of a block's rows (a hint for the memory system; no effect otherwise).
  void prefetch(const Block& b) const {
    const std::ptrdiff_t x = x_offset(b.x0 + 1);
    for (int iz = 0; iz < b.nz; ++iz) {
      for (int iy = 0; iy < b.ny; ++iy) {
        __builtin_prefetch(head_.data() + z_offset(b.z[iz]) + y_offset(b.y[iy]) + x);
      }
    }
  }

  // Visit every particle in the 27 cells around c (c included).
  template <class F>
  void for_each_near(Id c, F&& f) const {
    for_each_in(block_around(c), f);
  }
  // Visit the particles in the 9 cells entered through `face` (see block_entering).
  template <class F>
  void for_each_entering(Id c, int face, F&& f) const {
    for_each_in(block_entering(c, face), f);
  }
  template <class F>
  void for_each_in(const Block& b, F&& f) const {
    for (int iz = 0; iz < b.nz; ++iz) {
      for (int iy = 0; iy < b.ny; ++iy) {
        const Id* heads = head_.data() + z_offset(b.z[iz]) + y_offset(b.y[iy]);
        for (int ix = 0; ix < b.nx; ++ix) {
          for (Id j = heads[x_offset(b.x0 + ix)]; j != kNone; j = next_of(j)) f(j);
        }
      }
    }
  }

  static int wrap(int i, int n) {
    return i < 0 ? i + n : (i >= n ? i - n : i);
  }

 private:
  // interval_exit() along an axis without curvature, in closed form (the same values): the face
  // ahead, now if already (by round-off) past it, never without motion. Keeps the earlier exit.
  void linear_exit(int a, double s, double b, int ic, CellExit& best) const {
    const double lo = lo_[a] + ic * w_[a];
    const double s0 = s - L_ * round_nearest((s - (lo + 0.5 * w_[a])) * inv_L_);
    const double hi = lo + w_[a];
    const bool up = b > 0;
#if GRANSHEAR_SSE2
    // Branch-free (the direction of motion is a coin toss for the branch predictor).
    const __m128d vb = _mm_set_sd(b), zero = _mm_setzero_pd();
    const __m128d m_up = _mm_cmpgt_sd(vb, zero);
    const __m128d num =
        _mm_or_pd(_mm_and_pd(m_up, _mm_set_sd(hi - s0)), _mm_andnot_pd(m_up, _mm_set_sd(lo - s0)));
    const __m128d q = _mm_max_sd(_mm_div_sd(num, vb), zero);  // q > 0 ? q : +0
    const __m128d m_still = _mm_cmpeq_sd(vb, zero);
    const double dt = _mm_cvtsd_f64(
        _mm_or_pd(_mm_and_pd(m_still, _mm_set_sd(kNever)), _mm_andnot_pd(m_still, q)));
#else
    const double q = (up ? hi - s0 : lo - s0) / b;
    const double dt = b == 0 ? kNever : (q > 0 ? q : 0.0);
#endif
    // Keep the earlier exit, without a branch (which axis goes first is a coin toss too).
    const int earlier = -static_cast<int>(dt < best.dt);
    best.face ^= (best.face ^ (2 * a + static_cast<int>(up))) & earlier;
#if GRANSHEAR_SSE2
    best.dt =
        _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(dt), _mm_set_sd(best.dt)));  // dt < best ? dt : best
#else
    best.dt = dt < best.dt ? dt : best.dt;
#endif
  }

#if GRANSHEAR_SSE2
  // linear_exit()'s exit times along axes a and a + 1 (lanes 0 and 1) for cell coordinates i0,
  // i1; up gets the "moving up" bits. Lane by lane the same operations as linear_exit().
  __m128d linear_dt2(__m128d s, __m128d b, int a, int i0, int i1, int& up) const {
    const __m128d w = _mm_set_pd(w_[a + 1], w_[a]);
    const __m128d lo =
        _mm_add_pd(_mm_set_pd(lo_[a + 1], lo_[a]),
                   _mm_mul_pd(_mm_set_pd(static_cast<double>(i1), static_cast<double>(i0)), w));
    const __m128d k = _mm_set1_pd(0x1.8p52);  // round_nearest()
    const __m128d centre = _mm_add_pd(lo, _mm_mul_pd(_mm_set1_pd(0.5), w));
    const __m128d nr =
        _mm_sub_pd(_mm_add_pd(_mm_mul_pd(_mm_sub_pd(s, centre), _mm_set1_pd(inv_L_)), k), k);
    const __m128d s0 = _mm_sub_pd(s, _mm_mul_pd(_mm_set1_pd(L_), nr));
    const __m128d hi = _mm_add_pd(lo, w);
    const __m128d zero = _mm_setzero_pd();
    const __m128d m_up = _mm_cmpgt_pd(b, zero);
    const __m128d num =
        _mm_or_pd(_mm_and_pd(m_up, _mm_sub_pd(hi, s0)), _mm_andnot_pd(m_up, _mm_sub_pd(lo, s0)));
    const __m128d q = _mm_max_pd(_mm_div_pd(num, b), zero);
    const __m128d m_still = _mm_cmpeq_pd(b, zero);
    up = _mm_movemask_pd(m_up);
    return _mm_or_pd(_mm_and_pd(m_still, _mm_set1_pd(kNever)), _mm_andnot_pd(m_still, q));
  }
  // linear_exit()'s final step: keep the earlier exit (ties to the axis offered first).
  static void keep_earlier(CellExit& best, double dt, int face) {
    const int earlier = -static_cast<int>(dt < best.dt);
    best.face ^= (best.face ^ face) & earlier;
    best.dt = _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(dt), _mm_set_sd(best.dt)));
  }
#endif

  // link_[id + 1] is the member after id; link_[0] (the link of kNone) is kNone, so chains can
  // be followed without a test.
  Id& next_ref(Id id) {
    return link_[static_cast<std::size_t>(id + 1)];
  }
  Id next_of(Id id) const {
    return link_[static_cast<std::size_t>(id + 1)];
  }

  Id gather_checked(const Block& b, Id* out, Id cap) const {
    Id k = 0;
    for (int iz = 0; iz < b.nz; ++iz) {
      for (int iy = 0; iy < b.ny; ++iy) {
        const Id* heads = head_.data() + z_offset(b.z[iz]) + y_offset(b.y[iy]);
        for (int ix = 0; ix < b.nx; ++ix) {
          for (Id j = heads[x_offset(b.x0 + ix)]; j >= 0; j = next_of(j)) {
            if (k == cap) return -1;
            out[k++] = j;
          }
        }
      }
    }
    return k;
  }

  double L_ = 1, inv_L_ = 1;
  bool sheared_ = false;
  std::array<int, 3> n_{};
  std::array<double, 3> w_{}, lo_{};
  HugeVector<Id> head_, link_;
  std::vector<std::int32_t> off_[3];  // per-axis slot offsets (x_offset(), ...)
  static constexpr int kPad = 3;
  bool dense_ = false;
};

// The 3-D grid (spheres).
using ShearedCellGrid = ShearedCellGridD<3>;

}  // namespace granshear
