// The fast engine's pair kernel (pair_kernel.hpp) must be bit for bit predict_pair(), the
// engine's reference form, in every case of the contact equation and every Lees-Edwards image.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "core/rng.hpp"
#include "engine/pair_kernel.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/simd_scan_avx2.hpp"

namespace granshear {
namespace {

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// Random pairs near contact (most interesting), some overlapping, some far, some across the
// periodic and Lees-Edwards boundaries, at different local times.
template <bool Sheared>
void compare(double L, double shear_rate, double gamma0, std::uint64_t seed, bool same_time) {
  Rng rng(seed);
  const LeesEdwards le{L, shear_rate, gamma0};
  const double inv_L = 1.0 / L, sigma2 = 1.0;
  const PairKernel<Sheared> k = PairKernel<Sheared>::make(le, inv_L, sigma2);
  int finite = 0, zero = 0, graze = 0;
  for (int n = 0; n < 200000; ++n) {
    Particle a, b, c;
    for (Particle* p : {&a, &b, &c}) {
      p->r = {(rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L, (rng.uniform() - 0.5) * L};
      p->v = {rng.normal(), rng.normal(), rng.normal()};
      p->t = same_time ? 2.5 : 3 * rng.uniform();
    }
    // Put b (and c) close to a: separation of about 0.9 to 1.6 sigma, possibly across a face.
    const double scale = n % 7 == 0 ? 0.999999 + 1e-6 * rng.uniform() : 0.9 + 0.7 * rng.uniform();
    for (Particle* p : {&b, &c}) {
      Vec3 d{rng.normal(), rng.normal(), rng.normal()};
      d *= scale / norm(d);
      p->r = a.r + d;
      if (p == &c && n % 17 == 0) {
        // Grazing: c's relative velocity nearly tangent to the contact sphere (disc ~ 0, the
        // sqrt and the "disc < 0" select at their edge); exactly so when the clocks agree.
        const double dn = norm(d);
        const Vec3 rh = d * (-1.0 / dn);  // direction of a - c
        Vec3 e{rng.normal(), rng.normal(), rng.normal()};
        e = e - rh * dot(e, rh);
        e *= 1.0 / norm(e);
        const double sn = std::min(1.0, (1.0 + 1e-9 * (rng.uniform() - 0.5)) / dn);
        const double cs = std::sqrt(1.0 - sn * sn);
        const double speed = 0.5 + rng.uniform();
        c.v = a.v - (rh * (-cs) + e * sn) * speed;
        graze += 1;
      }
      if (n % 3 == 0) p->r.y += L;  // an image across the y boundary
      if (n % 5 == 0) p->r.x -= L;
      if (n % 11 == 0) p->r.z += L;
      if (Sheared && n % 3 == 0) p->r.x += gamma0 * L;
    }
    if (n % 13 == 0) b.v = a.v;  // no relative motion
    const double ref = predict_pair(a, b, le, inv_L, sigma2);
    ASSERT_EQ(bits(k(a, b)), bits(ref)) << "n = " << n;
    ASSERT_EQ(bits(k(b, a)), bits(predict_pair(b, a, le, inv_L, sigma2))) << "n = " << n;
    finite += ref < kNever;
    // A sphere at the reference time: the `at` and `two` forms.
    Particle a2 = a, b2 = b;
    const double t = std::max({a.t, b.t, c.t});
    a2.r = a.position_at(t);
    a2.t = t;
    b2.r = b.position_at(t);
    b2.t = t;
    const double r2 = predict_pair(a2, c, le, inv_L, sigma2);
    zero += r2 == t;
    ASSERT_EQ(bits(k.at(a2, t, c)), bits(r2)) << "n = " << n;
    double ta, tb;
    k.two(a2, b2, t, c, ta, tb);
    ASSERT_EQ(bits(ta), bits(r2)) << "n = " << n;
    ASSERT_EQ(bits(tb), bits(predict_pair(b2, c, le, inv_L, sigma2))) << "n = " << n;
    // Against itself: never.
    ASSERT_EQ(k(a, a), kNever);
    ASSERT_EQ(k.at(a2, t, a2), kNever);
#if GRANSHEAR_SSE2
    // The two-lane SSE2 forms the engine's scans use, lane by lane (exact equality of bits:
    // each lane performs the scalar operation sequence, so no tolerance).
    // pair_against_one: the colliding pair (a2, b2) at time t against c, lanes (a2, c) and (b2, c).
    const auto P = PairKernel<Sheared>::pair_lanes(a2, b2, t);
    alignas(16) double lanes[2];
    _mm_store_pd(lanes, k.pair_against_one(P, t, c));
    ASSERT_EQ(bits(lanes[0]), bits(r2)) << "n = " << n;
    ASSERT_EQ(bits(lanes[1]), bits(predict_pair(b2, c, le, inv_L, sigma2))) << "n = " << n;
    // ... and against one of its own members (never: the kernel of a sphere with itself).
    _mm_store_pd(lanes, k.pair_against_one(P, t, a2));
    ASSERT_EQ(lanes[0], kNever);
    ASSERT_EQ(bits(lanes[1]), bits(predict_pair(b2, a2, le, inv_L, sigma2))) << "n = " << n;
    // one_against_two: a against two candidates at any local times, lanes (a, b) and (a, c).
    _mm_store_pd(lanes, k.one_against_two(a, b, c));
    ASSERT_EQ(bits(lanes[0]), bits(ref)) << "n = " << n;
    ASSERT_EQ(bits(lanes[1]), bits(predict_pair(a, c, le, inv_L, sigma2))) << "n = " << n;
    _mm_store_pd(lanes, k.one_against_two(c, a, c));
    ASSERT_EQ(bits(lanes[0]), bits(predict_pair(c, a, le, inv_L, sigma2))) << "n = " << n;
    ASSERT_EQ(lanes[1], kNever);
#endif
#if GRANSHEAR_AVX2
    if (simd_scan::avx2_available()) {
      // The four-lane AVX2 forms (simd_scan_avx2.hpp), lane by lane, through the entry points
      // the engine calls: a against (b, c, a, c); the pair (a2, b2) against (c, a2).
      const Particle four[4] = {b, c, a, c};
      const std::int32_t ids[4] = {0, 1, 2, 3};
      double res[8];
      std::int32_t hit[4];
      simd_scan::one_against_quads(k, a, four, ids, 4, res, hit);
      const double ac = predict_pair(a, c, le, inv_L, sigma2);
      ASSERT_EQ(bits(res[0]), bits(ref)) << "n = " << n;
      ASSERT_EQ(bits(res[1]), bits(ac)) << "n = " << n;
      ASSERT_EQ(res[2], kNever);
      ASSERT_EQ(bits(res[3]), bits(ac)) << "n = " << n;
      const Particle two[2] = {c, a2};
      simd_scan::pair_against_pairs(k, a2, b2, t, two, ids, 2, res, hit);
      ASSERT_EQ(bits(res[0]), bits(r2)) << "n = " << n;
      ASSERT_EQ(bits(res[1]), bits(predict_pair(b2, c, le, inv_L, sigma2))) << "n = " << n;
      ASSERT_EQ(res[2], kNever);
      ASSERT_EQ(bits(res[3]), bits(predict_pair(b2, a2, le, inv_L, sigma2))) << "n = " << n;
    }
#endif
  }
  EXPECT_GT(finite, 10000);  // the sample covers collisions, not just misses
  EXPECT_GT(zero, 10);       // and overlapping approaching pairs (collide at once)
  EXPECT_GT(graze, 1000);    // and near-tangent approaches
}

TEST(PairKernel, UnshearedMatchesPredictPair) {
  compare<false>(9.7, 0.0, 0.0, 1, false);
  compare<false>(9.7, 0.0, 0.0, 2, true);
}
TEST(PairKernel, ShearedMatchesPredictPair) {
  compare<true>(9.7, 1.0, 0.3, 3, false);
  compare<true>(9.7, -0.7, -0.49, 4, true);
  compare<true>(6.1, 0.0, 0.25, 5, false);  // a static offset
}
TEST(PairKernel, ShearedKernelWithoutShearMatchesToo) {
  compare<true>(9.7, 0.0, 0.0, 6, false);
}

}  // namespace
}  // namespace granshear
