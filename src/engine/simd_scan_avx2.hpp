#pragma once
// Four-lane (AVX2) forms of the scans' first passes (simd_scan.hpp), chosen at run time: the
// build stays portable (x86-64 with SSE2), and on a CPU with AVX2 the engine runs these where a
// scan has four or more lanes' worth of pair tests. Each lane performs exactly the operations
// of the two-lane forms (PairKernel::one_against_two, pair_against_one), which perform those
// of the scalar ones; no FMA (target "avx2" only, and the engine builds with
// -ffp-contract=off), so the results, and the trajectories, are bit for bit the same
// (lane by lane in tests/unit/engine_pair_kernel_test.cpp; whole runs with EngineOptions::avx2
// = 0 against automatic in tests/unit/engine_avx2_test.cpp).
//
// Everything of 256 bits stays inside these functions (compiled for AVX2): the engine calls them
// with pointers only, so nothing crosses into code built for SSE2 alone.
#include <cstdint>
#include <cstdlib>

#include "engine/pair_kernel.hpp"
#include "engine/particle.hpp"
#include "engine/simd.hpp"
#include "engine/simd_scan.hpp"

#if GRANSHEAR_SSE2 && defined(__x86_64__) && defined(__GNUC__)
#define GRANSHEAR_AVX2 1
#include <immintrin.h>
#else
#define GRANSHEAR_AVX2 0
#endif

namespace granshear::simd_scan {

#if GRANSHEAR_AVX2
// Whether this CPU runs AVX2 (asked once); GRANSHEAR_NO_AVX2=1 in the environment says no.
inline bool avx2_available() {
  static const bool yes = [] {
    const char* off = std::getenv("GRANSHEAR_NO_AVX2");
    if (off != nullptr && off[0] != '\0' && off[0] != '0') return false;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

namespace avx2_detail {
#define GRANSHEAR_AVX2_FN [[gnu::always_inline, gnu::target("avx2")]] inline

GRANSHEAR_AVX2_FN __m256d round4(__m256d x) {
  const __m256d k = _mm256_set1_pd(0x1.8p52);
  return _mm256_sub_pd(_mm256_add_pd(x, k), k);  // round_nearest(), as PairKernel::round2
}

// PairKernel::image2 in four lanes.
template <bool S>
GRANSHEAR_AVX2_FN void image4(const PairKernel<S>& k, __m256d& dx, __m256d& dy, __m256d& dz,
                              __m256d& dvx, __m256d ref) {
  const __m256d vL = _mm256_set1_pd(k.L), vinv = _mm256_set1_pd(k.inv_L);
  if constexpr (S) {
    const __m256d gamma =
        _mm256_add_pd(_mm256_set1_pd(k.gamma0), _mm256_mul_pd(_mm256_set1_pd(k.shear_rate), ref));
    const __m256d ny = round4(_mm256_mul_pd(dy, vinv));
    dy = _mm256_sub_pd(dy, _mm256_mul_pd(ny, vL));
    dx = _mm256_sub_pd(dx, _mm256_mul_pd(_mm256_mul_pd(ny, gamma), vL));
    dvx = _mm256_sub_pd(dvx, _mm256_mul_pd(ny, _mm256_set1_pd(k.image_velocity)));
    dx = _mm256_sub_pd(
        dx, _mm256_mul_pd(
                vL, round4(_mm256_mul_pd(_mm256_sub_pd(dx, _mm256_mul_pd(gamma, dy)), vinv))));
  } else {
    dy = _mm256_sub_pd(dy, _mm256_mul_pd(round4(_mm256_mul_pd(dy, vinv)), vL));
    dx = _mm256_sub_pd(dx, _mm256_mul_pd(vL, round4(_mm256_mul_pd(dx, vinv))));
  }
  dz = _mm256_sub_pd(dz, _mm256_mul_pd(vL, round4(_mm256_mul_pd(dz, vinv))));
}

// PairKernel::contact2 in four lanes.
GRANSHEAR_AVX2_FN __m256d contact4(__m256d dx, __m256d dy, __m256d dz, __m256d dvx, __m256d dvy,
                                   __m256d dvz, __m256d ref, double sigma2) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d b = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy)),
                                  _mm256_mul_pd(dz, dvz));
  const __m256d gap =
      _mm256_sub_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                  _mm256_mul_pd(dz, dz)),
                    _mm256_set1_pd(sigma2));
  const __m256d v2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy)),
                                   _mm256_mul_pd(dvz, dvz));
  const __m256d disc = _mm256_sub_pd(_mm256_mul_pd(b, b), _mm256_mul_pd(v2, gap));
  const __m256d sq = _mm256_sqrt_pd(_mm256_max_pd(disc, zero));
  const __m256d nb = _mm256_xor_pd(b, _mm256_set1_pd(-0.0));
  const __m256d tc = _mm256_div_pd(gap, _mm256_add_pd(nb, sq));
  const __m256d ct = _mm256_andnot_pd(_mm256_cmp_pd(gap, zero, _CMP_LE_OS), tc);
  const __m256d t = _mm256_add_pd(ref, ct);
  const __m256d never =
      _mm256_or_pd(_mm256_cmp_pd(b, zero, _CMP_GE_OS), _mm256_cmp_pd(disc, zero, _CMP_LT_OS));
  return _mm256_or_pd(_mm256_and_pd(never, _mm256_set1_pd(kNever)), _mm256_andnot_pd(never, t));
}

// Lanes (v0, v1, v2, v3) and r + v dt in each lane (no lambdas here: they would not be
// compiled for AVX2).
GRANSHEAR_AVX2_FN __m256d lanes4(double v0, double v1, double v2, double v3) {
  return _mm256_set_pd(v3, v2, v1, v0);
}
GRANSHEAR_AVX2_FN __m256d advanced4(__m256d r, __m256d v, __m256d dt) {
  return _mm256_add_pd(r, _mm256_mul_pd(v, dt));
}

// PairKernel::one_against_two for four candidates c0..c3.
template <bool S>
GRANSHEAR_AVX2_FN __m256d one_against_four(const PairKernel<S>& k, const Particle& a,
                                           const Particle& c0, const Particle& c1,
                                           const Particle& c2, const Particle& c3) {
  const __m256d at = _mm256_set1_pd(a.t), ot = lanes4(c0.t, c1.t, c2.t, c3.t);
  const __m256d ref = _mm256_max_pd(ot, at);
  const __m256d ta = _mm256_sub_pd(ref, at), to = _mm256_sub_pd(ref, ot);
  const __m256d cvx = lanes4(c0.v.x, c1.v.x, c2.v.x, c3.v.x);
  const __m256d cvy = lanes4(c0.v.y, c1.v.y, c2.v.y, c3.v.y);
  const __m256d cvz = lanes4(c0.v.z, c1.v.z, c2.v.z, c3.v.z);
  const __m256d avx = _mm256_set1_pd(a.v.x), avy = _mm256_set1_pd(a.v.y),
                avz = _mm256_set1_pd(a.v.z);
  __m256d dx = _mm256_sub_pd(advanced4(_mm256_set1_pd(a.r.x), avx, ta),
                             advanced4(lanes4(c0.r.x, c1.r.x, c2.r.x, c3.r.x), cvx, to));
  __m256d dy = _mm256_sub_pd(advanced4(_mm256_set1_pd(a.r.y), avy, ta),
                             advanced4(lanes4(c0.r.y, c1.r.y, c2.r.y, c3.r.y), cvy, to));
  __m256d dz = _mm256_sub_pd(advanced4(_mm256_set1_pd(a.r.z), avz, ta),
                             advanced4(lanes4(c0.r.z, c1.r.z, c2.r.z, c3.r.z), cvz, to));
  __m256d dvx = _mm256_sub_pd(avx, cvx);
  const __m256d dvy = _mm256_sub_pd(avy, cvy), dvz = _mm256_sub_pd(avz, cvz);
  image4(k, dx, dy, dz, dvx, ref);
  return contact4(dx, dy, dz, dvx, dvy, dvz, ref, k.sigma2);
}

// PairKernel::pair_against_one for two candidates c and d: lanes (a, c), (b, c), (a, d), (b, d).
template <bool S>
GRANSHEAR_AVX2_FN __m256d pair_against_two(const PairKernel<S>& k, const Particle& a,
                                           const Particle& b, double ref, const Particle& c,
                                           const Particle& d) {
  // The candidates at ref, in scalar arithmetic as pair_against_one computes them.
  const double tc = ref - c.t, td = ref - d.t;
  const double cx = c.r.x + c.v.x * tc, cy = c.r.y + c.v.y * tc, cz = c.r.z + c.v.z * tc;
  const double ex = d.r.x + d.v.x * td, ey = d.r.y + d.v.y * td, ez = d.r.z + d.v.z * td;
  __m256d dx = _mm256_sub_pd(lanes4(a.r.x, b.r.x, a.r.x, b.r.x), lanes4(cx, cx, ex, ex));
  __m256d dy = _mm256_sub_pd(lanes4(a.r.y, b.r.y, a.r.y, b.r.y), lanes4(cy, cy, ey, ey));
  __m256d dz = _mm256_sub_pd(lanes4(a.r.z, b.r.z, a.r.z, b.r.z), lanes4(cz, cz, ez, ez));
  __m256d dvx =
      _mm256_sub_pd(lanes4(a.v.x, b.v.x, a.v.x, b.v.x), lanes4(c.v.x, c.v.x, d.v.x, d.v.x));
  const __m256d dvy =
      _mm256_sub_pd(lanes4(a.v.y, b.v.y, a.v.y, b.v.y), lanes4(c.v.y, c.v.y, d.v.y, d.v.y));
  const __m256d dvz =
      _mm256_sub_pd(lanes4(a.v.z, b.v.z, a.v.z, b.v.z), lanes4(c.v.z, c.v.z, d.v.z, d.v.z));
  const __m256d vref = _mm256_set1_pd(ref);
  image4(k, dx, dy, dz, dvx, vref);
  return contact4(dx, dy, dz, dvx, dvy, dvz, vref, k.sigma2);
}
// The hit[] entries of one four-lane result: `first` if lanes 0-1 hold a finite time, `second`
// if lanes 2-3 do (branch-free, as the two-lane scans list theirs).
GRANSHEAR_AVX2_FN std::int32_t list_hits(__m256d t, std::int32_t first, std::int32_t second,
                                         std::int32_t* hit, std::int32_t hits) {
  const int mask = _mm256_movemask_pd(_mm256_cmp_pd(t, _mm256_set1_pd(kNever), _CMP_LT_OS));
  hit[hits] = first;
  hits += (mask & 3) != 0;
  hit[hits] = second;
  return hits + ((mask & 12) != 0);
}
#undef GRANSHEAR_AVX2_FN
}  // namespace avx2_detail

// one_against_pairs() for the candidates ids[0, n_even) (n_even even), four at a time and the
// last two (if n_even is not a multiple of 4) by one_against_pairs() itself: the same res[]
// and the same hit[] entries (even indices m whose lanes (m, m + 1) hold a finite time, in
// increasing order). Returns the number of hits.
template <bool S>
[[gnu::target("avx2"), gnu::noinline]] std::int32_t one_against_quads(
    const PairKernel<S>& k, const Particle& a, const Particle* p, const std::int32_t* ids,
    std::int32_t n_even, double* res, std::int32_t* hit) {
  std::int32_t hits = 0, m = 0;
  for (; m + 4 <= n_even; m += 4) {
    const __m256d t =
        avx2_detail::one_against_four(k, a, p[ids[m]], p[ids[m + 1]], p[ids[m + 2]], p[ids[m + 3]]);
    _mm256_storeu_pd(res + m, t);
    hits = avx2_detail::list_hits(t, m, m + 2, hit, hits);
  }
  return one_against_pairs(k, a, p, ids, n_even, res, hit, m, hits);
}

// pair_against_each() for the candidates ids[0, n), two at a time and the last one (if n is
// odd) by pair_against_each() itself: the same res[] (res[2 m], res[2 m + 1] for (a, ids[m]),
// (b, ids[m])) and hit[] entries. Returns the number of hits.
template <bool S>
[[gnu::target("avx2"), gnu::noinline]] std::int32_t pair_against_pairs(
    const PairKernel<S>& k, const Particle& a, const Particle& b, double t, const Particle* p,
    const std::int32_t* ids, std::int32_t n, double* res, std::int32_t* hit) {
  std::int32_t hits = 0, m = 0;
  for (; m + 2 <= n; m += 2) {
    const __m256d r = avx2_detail::pair_against_two(k, a, b, t, p[ids[m]], p[ids[m + 1]]);
    _mm256_storeu_pd(res + 2 * m, r);
    hits = avx2_detail::list_hits(r, m, m + 1, hit, hits);
  }
  return pair_against_each(k, a, b, t, p, ids, n, res, hit, m, hits);
}
#else
inline bool avx2_available() {
  return false;
}
#endif

}  // namespace granshear::simd_scan
