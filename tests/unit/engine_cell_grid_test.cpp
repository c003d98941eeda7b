// Cell exits in sheared coordinates: the predicted exit time and face agree with a fine sampling
// of the exact trajectory, and the neighbourhood contains every sphere that can touch.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "core/rng.hpp"
#include "engine/crossing_time.hpp"
#include "engine/sheared_cell_grid.hpp"

namespace granshear {
namespace {

TEST(CrossingTime, UpwardRootsOfLinesAndParabolas) {
  EXPECT_DOUBLE_EQ(first_upward_crossing(0, 2, -1), 0.5);  // line
  EXPECT_EQ(first_upward_crossing(0, -2, -1), kNever);     // moving away
  EXPECT_EQ(first_upward_crossing(0, 1, 0), 0);            // on the edge, moving out
  EXPECT_EQ(first_upward_crossing(0, -1, 1e-17), kNever);  // round-off outside, moving in
  // Parabola turning back before the edge: s = -1 + 2 t - 2 t^2 peaks at -1/2.
  EXPECT_EQ(first_upward_crossing(-2, 2, -1), kNever);
  // Parabola reaching it: s = -1 + 3 t - 2 t^2 = 0 at t = 1/2 (and t = 1, going down).
  EXPECT_NEAR(first_upward_crossing(-2, 3, -1), 0.5, 1e-15);
  // Accelerating towards it from behind: s = -1 - t + t^2 = 0 at t = (1 + sqrt 5)/2.
  EXPECT_NEAR(first_upward_crossing(1, -1, -1), 0.5 * (1 + std::sqrt(5.0)), 1e-14);
  // Just inside the far face after entering, decelerating: comes back after -b/c.
  EXPECT_NEAR(first_upward_crossing(1, -1, 0), 1.0, 1e-15);
}

TEST(ShearedCellGrid, ExitMatchesSampledTrajectory) {
  Rng rng(5);
  ShearedCellGrid g;
  const double L = 12.0, a = 0.9;
  g.init(L, true, 1.0, 1);
  for (int k = 0; k < 2000; ++k) {
    const double gamma = -0.5 + rng.uniform();
    const Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
    const Vec3 v{3 * rng.normal(), rng.normal(), rng.normal()};
    const auto c = g.cell_of(r, gamma);
    const auto ex = g.exit(c, r, v, gamma, a);
    ASSERT_LT(ex.dt, kNever);
    // Sample the trajectory: the cell (in sheared coordinates at each moment) is c until dt,
    // then the neighbour through the reported face.
    for (double f : {0.1, 0.5, 0.9, 0.999}) {
      const double t = f * ex.dt;
      const Vec3 rt = r + v * t;
      EXPECT_EQ(g.cell_of(rt, gamma + a * t), c) << "k=" << k << " f=" << f;
    }
    const double t = ex.dt * (1 + 1e-9) + 1e-12;
    const Vec3 rt = r + v * t;
    EXPECT_EQ(g.cell_of(rt, gamma + a * t), g.neighbour(c, ex.face)) << "k=" << k;
  }
}

// The two-lane exit computation is the one-axis-at-a-time definition bit for bit (tolerance
// zero: the engine's results must not depend on which form runs), including the edge cases of
// positions on or just past a face, unwrapped positions (a box away) and zero velocities.
TEST(ShearedCellGrid, FastExitIsBitIdenticalToReference) {
  Rng rng(7);
  for (const bool sheared : {false, true}) {
    ShearedCellGrid g;
    const double L = 11.7, a = sheared ? 0.8 : 0.0;
    g.init(L, sheared, 1.0, 1);
    for (int k = 0; k < 20000; ++k) {
      const double gamma = sheared ? -0.5 + rng.uniform() : 0.0;
      Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
      Vec3 v{rng.normal(), rng.normal(), rng.normal()};
      const auto c = g.cell_of(r, gamma);
      if (k % 5 == 1) r.y = g.coords(c)[1] * g.widths()[1] - 0.5 * L;  // on the low y face
      if (k % 5 == 2) r.z += L;                                        // a box away
      if (k % 7 == 3) v.y = 0;
      if (k % 11 == 4) v = Vec3{0, 0, 0};
      const auto fast =
          sheared ? g.exit_of<true>(c, r, v, gamma, a) : g.exit_of<false>(c, r, v, gamma, a);
      const auto ref = sheared ? g.exit_reference<true>(c, r, v, gamma, a)
                               : g.exit_reference<false>(c, r, v, gamma, a);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(fast.dt), std::bit_cast<std::uint64_t>(ref.dt))
          << "k=" << k << " sheared=" << sheared;
      ASSERT_EQ(fast.face, ref.face) << "k=" << k << " sheared=" << sheared;
    }
  }
}

TEST(ShearedCellGrid, CellsAreWideEnoughForAnyStrainInRange) {
  // Two points at distance sigma at any |gamma| <= 1/2 lie in neighbouring cells.
  Rng rng(6);
  ShearedCellGrid g;
  const double L = 9.3;
  g.init(L, true, 1.0, 1);
  for (int k = 0; k < 20000; ++k) {
    const double gamma = -0.5 + rng.uniform();
    const Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
    Vec3 d{rng.normal(), rng.normal(), rng.normal()};
    d *= 1.0 / norm(d);
    const auto ci = g.cell_of(r, gamma), cj = g.cell_of(r + d, gamma);
    const auto a = g.coords(ci), b = g.coords(cj);
    for (int ax = 0; ax < 3; ++ax) {
      int diff = std::abs(a[ax] - b[ax]);
      diff = std::min(diff, g.dims()[ax] - diff);
      EXPECT_LE(diff, 1);
    }
  }
}

TEST(ShearedCellGrid, RefusesTooSmallBox) {
  ShearedCellGrid g;
  EXPECT_THROW(g.init(4.2, true, 1.0, 10), std::invalid_argument);  // 4.2 / 1.118 < 4 cells
  EXPECT_NO_THROW(g.init(4.2, false, 1.0, 10));
}

// n spheres at uniform random positions in a sheared grid of side kGatherBox, binned at strain
// gamma: the input of the gather tests below.
constexpr double kGatherBox = 7.3;
ShearedCellGrid random_sheared_grid(int n, std::uint64_t seed, double gamma) {
  ShearedCellGrid g;
  g.init(kGatherBox, true, 1.0, n);
  Rng rng(seed);
  const double L = kGatherBox;
  for (int i = 0; i < n; ++i) {
    const Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
    g.insert(i, g.cell_of(r, gamma));
  }
  return g;
}

// The rebuild's one-pass gather of the 13 forward neighbours lists exactly the members of the
// three forward_half() blocks, in the same order (the order the pairs are offered in), for
// dilute and dense grids, cells on every face of the box (wrapping), and crowded cells (members
// beyond the branch-free slots). Exact comparison: these are integer lists.
TEST(ShearedCellGrid, ForwardGatherEqualsForwardHalfBlocks) {
  for (const double density : {0.25, 0.85, 2.5}) {
    const int n = static_cast<int>(density * kGatherBox * kGatherBox * kGatherBox);
    const ShearedCellGrid g = random_sheared_grid(n, 17, 0.3);
    const auto& d = g.dims();
    std::vector<ShearedCellGrid::Id> a(4096), b(4096);
    long members = 0;
    for (int z = 0; z < d[2]; ++z) {
      for (int y = 0; y < d[1]; ++y) {
        for (int x = 0; x < d[0]; ++x) {
          const auto c = ShearedCellGrid::pack(x, y, z);
          const auto na = g.gather_forward(c, a.data(), static_cast<int>(a.size()));
          ASSERT_GE(na, 0);
          int nb = 0;
          for (const auto& blk : g.forward_half(c)) {
            const auto got = g.gather(blk, b.data() + nb, static_cast<int>(b.size()) - nb);
            ASSERT_GE(got, 0);
            nb += got;
          }
          ASSERT_EQ(na, nb) << "cell " << x << " " << y << " " << z << " density " << density;
          for (int k = 0; k < na; ++k) ASSERT_EQ(a[k], b[k]);
          members += na;
          // Too small an output buffer: refused, never overrun.
          if (na > 39) {
            EXPECT_EQ(g.gather_forward(c, a.data(), 39), -1);
          }
        }
      }
    }
    // Every sphere is a forward neighbour of 13 cells.
    EXPECT_EQ(members, 13L * n);
  }
}

// The crossing's gather of the 9 entered cells lists exactly the members of
// gather(block_entering(c, face)), in the same order, for every cell and face (wrapping at
// every side of the box), dilute, dense and crowded grids. Exact: integer lists.
TEST(ShearedCellGrid, EnteringGatherEqualsEnteringBlock) {
  for (const double density : {0.25, 0.85, 2.5}) {
    const int n = static_cast<int>(density * kGatherBox * kGatherBox * kGatherBox);
    const ShearedCellGrid g = random_sheared_grid(n, 23, -0.2);
    const auto& d = g.dims();
    std::vector<ShearedCellGrid::Id> a(4096), b(4096);
    long members = 0;
    for (int z = 0; z < d[2]; ++z) {
      for (int y = 0; y < d[1]; ++y) {
        for (int x = 0; x < d[0]; ++x) {
          const auto c = ShearedCellGrid::pack(x, y, z);
          for (int face = 0; face < 6; ++face) {
            const auto na = g.gather_entering(c, face, a.data(), static_cast<int>(a.size()));
            const auto nb =
                g.gather(g.block_entering(c, face), b.data(), static_cast<int>(b.size()));
            ASSERT_GE(na, 0);
            ASSERT_EQ(na, nb) << "cell " << x << " " << y << " " << z << " face " << face;
            for (int k = 0; k < na; ++k) ASSERT_EQ(a[k], b[k]);
            members += na;
            if (na > 27) {
              EXPECT_EQ(g.gather_entering(c, face, a.data(), 27), -1);
            }
          }
        }
      }
    }
    // Every sphere is in the entered layer of 9 cells for each of the 6 faces.
    EXPECT_EQ(members, 54L * n);
  }
}

}  // namespace
}  // namespace granshear

// The grid of hard disks (d = 2, docs/two-dimensions.md): one z layer; every neighbourhood is the
// 3 x 3 cells around (no cell listed twice), the forward half is 4 cells, the entered layer 3,
// the union of two neighbouring cells' blocks 3 or 4 cells per axis in x and y; every gather lists
// each member once, and the fast gathers equal the block gathers exactly.
namespace granshear {
namespace {

TEST(ShearedCellGrid2D, NeighbourhoodsHaveNoZAxis) {
  const double L = 12.0;
  for (const double density : {0.3, 0.9, 3.0}) {
    const int n = static_cast<int>(density * L * L);
    ShearedCellGridD<2> g;
    g.init(L, true, 1.0, n);
    ASSERT_EQ(g.dims()[2], 1);
    Rng rng(31);
    std::vector<int> cell(n);
    for (int i = 0; i < n; ++i) {
      const Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, 0.0};
      cell[i] = g.cell_of(r, 0.2);
      g.insert(i, cell[i]);
    }
    // A z velocity of 0 never leaves through a z face.
    const auto ex = g.exit(cell[0], Vec3{0, 0, 0}, Vec3{0, 0, 0}, 0.2, 0.0);
    EXPECT_EQ(ex.dt, kNever);
    const auto& d = g.dims();
    std::vector<ShearedCellGridD<2>::Id> a(4096), b(4096);
    long around = 0, forward = 0, entering = 0, unions = 0;
    for (int y = 0; y < d[1]; ++y) {
      for (int x = 0; x < d[0]; ++x) {
        const auto c = ShearedCellGridD<2>::pack(x, y, 0);
        const auto blk = g.block_around(c);
        EXPECT_EQ(blk.nx * blk.ny * blk.nz, 9);
        around += g.gather(blk, a.data(), 4096);
        const auto nf = g.gather_forward(c, a.data(), 4096);
        int nb = 0;
        for (const auto& f : g.forward_half(c)) nb += g.gather(f, b.data() + nb, 4096 - nb);
        ASSERT_EQ(nf, nb);
        for (int k = 0; k < nf; ++k) ASSERT_EQ(a[k], b[k]);
        forward += nf;
        for (int face = 0; face < 4; ++face) {
          const auto ne = g.gather_entering(c, face, a.data(), 4096);
          const auto nbe = g.gather(g.block_entering(c, face), b.data(), 4096);
          ASSERT_EQ(ne, nbe) << "face " << face;
          for (int k = 0; k < ne; ++k) ASSERT_EQ(a[k], b[k]);
          entering += ne;
        }
        // The union with the cell diagonally ahead: 4 x 4 cells, each member once.
        typename ShearedCellGridD<2>::Block u;
        ASSERT_TRUE(
            g.block_union(c, ShearedCellGridD<2>::pack((x + 1) % d[0], (y + 1) % d[1], 0), u));
        EXPECT_EQ(u.nx * u.ny * u.nz, 16);
        const auto nu = g.gather(u, a.data(), 4096);
        std::vector<int> seen(n, 0);
        for (int k = 0; k < nu; ++k) ASSERT_EQ(++seen[a[k]], 1) << "listed twice";
        unions += nu;
      }
    }
    EXPECT_EQ(around, 9L * n);
    EXPECT_EQ(forward, 4L * n);
    EXPECT_EQ(entering, 4L * 3L * n);
    EXPECT_EQ(unions, 16L * n);
  }
}

// The heads are stored by tiles of cells (sheared_cell_grid.hpp): every cell has a slot of its
// own below slot_count(), for grids whose sides are not multiples of the tile (padding), in 3-D
// and 2-D; and gathers of every block shape list, cell by cell in block order (z, y, x), the
// members whose position bins into that cell (latest insert first), whatever the layout.
template <int Dim>
void check_layout(double L, bool sheared, int n, std::uint64_t seed) {
  ShearedCellGridD<Dim> g;
  g.init(L, sheared, 1.0, n);
  const auto& d = g.dims();
  std::vector<char> used(static_cast<std::size_t>(g.slot_count()), 0);
  for (int z = 0; z < d[2]; ++z) {
    for (int y = 0; y < d[1]; ++y) {
      for (int x = 0; x < d[0]; ++x) {
        const auto s = g.slot(ShearedCellGridD<Dim>::pack(x, y, z));
        ASSERT_GE(s, 0);
        ASSERT_LT(s, g.slot_count());
        ASSERT_EQ(used[static_cast<std::size_t>(s)], 0) << x << " " << y << " " << z;
        used[static_cast<std::size_t>(s)] = 1;
      }
    }
  }
  Rng rng(seed);
  std::vector<typename ShearedCellGridD<Dim>::Id> cell(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Vec3 r{(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L,
                 Dim == 2 ? 0.0 : (rng.uniform() - 0.5) * L};
    cell[static_cast<std::size_t>(i)] = g.cell_of(r, 0.1);
    g.insert(i, cell[static_cast<std::size_t>(i)]);
  }
  auto wrapped = [&](int k, int a) { return ((k % d[a]) + d[a]) % d[a]; };
  std::vector<typename ShearedCellGridD<Dim>::Id> got(8192), want;
  for (int z = 0; z < d[2]; ++z) {
    for (int y = 0; y < d[1]; ++y) {
      for (int x = 0; x < d[0]; ++x) {
        const auto c = ShearedCellGridD<Dim>::pack(x, y, z);
        const auto other = ShearedCellGridD<Dim>::pack(wrapped(x + 1, 0), wrapped(y - 1, 1),
                                                       Dim == 2 ? 0 : wrapped(z + 1, 2));
        typename ShearedCellGridD<Dim>::Block u;
        ASSERT_TRUE(g.block_union(c, other, u));
        for (const auto& b :
             {g.block_around(c), g.block_entering(c, 1), g.block_entering(c, 2), u}) {
          want.clear();
          for (int iz = 0; iz < b.nz; ++iz) {
            for (int iy = 0; iy < b.ny; ++iy) {
              for (int ix = 0; ix < b.nx; ++ix) {
                const auto cc =
                    ShearedCellGridD<Dim>::pack(wrapped(b.x0 + ix, 0), b.y[iy], b.z[iz]);
                for (int i = n - 1; i >= 0; --i) {
                  if (cell[static_cast<std::size_t>(i)] == cc) want.push_back(i);
                }
              }
            }
          }
          const auto k = g.gather(b, got.data(), static_cast<int>(got.size()));
          ASSERT_EQ(k, static_cast<int>(want.size())) << x << " " << y << " " << z;
          for (int m = 0; m < k; ++m)
            ASSERT_EQ(got[static_cast<std::size_t>(m)], want[static_cast<std::size_t>(m)]);
        }
      }
    }
  }
}

TEST(ShearedCellGrid, TiledSlotsAreDistinctAndGathersFollowPositions) {
  check_layout<3>(7.3, true, 40, 5);    // 6 x 7 x 7 cells: padded tiles along every axis
  check_layout<3>(9.0, false, 700, 6);  // 9 x 9 x 9, dense: crowded cells
  check_layout<2>(7.3, true, 30, 7);    // 6 x 7 disks' cells
}

}  // namespace
}  // namespace granshear
