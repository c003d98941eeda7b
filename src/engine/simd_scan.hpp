#pragma once
// The first passes of the engine's two-pass neighbour scans, two pair tests per SSE2
// computation (PairKernel's two-lane forms): the kernel for every candidate is stored, and the
// candidates with a finite result are listed without a branch, so that the second pass (the
// offers to the best-pair trackers, in the engine) touches only those. Each lane performs the
// scalar operations, so the results are bit for bit those of PairKernel's scalar forms, which
// the engine uses instead when GRANSHEAR_SSE2 is 0 (simd.hpp).
#include <cstdint>

#include "engine/pair_kernel.hpp"
#include "engine/particle.hpp"
#include "engine/simd.hpp"

namespace granshear::simd_scan {

#if GRANSHEAR_SSE2
// Sphere a against the candidates ids[0, n_even) (n_even even), two at a time: the kernel
// results in res[0, n_even), and in hit[0, returned) the even indices m whose lanes (m, m + 1)
// hold a finite time. `p` is the particle array the ids index. From `first` on (even), after
// `hits` entries already listed (the AVX2 scans end with these: simd_scan_avx2.hpp).
template <bool S>
[[gnu::always_inline]] inline std::int32_t one_against_pairs(
    const PairKernel<S>& k, const Particle& a, const Particle* p, const std::int32_t* ids,
    std::int32_t n_even, double* res, std::int32_t* hit, std::int32_t first = 0,
    std::int32_t hits = 0) {
  for (std::int32_t m = first; m < n_even; m += 2) {
    const __m128d t = k.one_against_two(a, p[ids[m]], p[ids[m + 1]]);
    _mm_store_pd(res + m, t);
    hit[hits] = m;
    hits += _mm_movemask_pd(_mm_cmplt_pd(t, _mm_set1_pd(kNever))) != 0;
  }
  return hits;
}

// The colliding pair (a, b), both at time t, against each candidate ids[0, n): the results for
// (a, ids[m]) and (b, ids[m]) in res[2 m] and res[2 m + 1], and in hit[0, returned) the indices
// m with a finite result. From `first` on, after `hits` entries already listed.
template <bool S>
[[gnu::always_inline]] inline std::int32_t pair_against_each(
    const PairKernel<S>& k, const Particle& a, const Particle& b, double t, const Particle* p,
    const std::int32_t* ids, std::int32_t n, double* res, std::int32_t* hit, std::int32_t first = 0,
    std::int32_t hits = 0) {
  const auto lanes = PairKernel<S>::pair_lanes(a, b, t);
  for (std::int32_t m = first; m < n; ++m) {
    const __m128d r = k.pair_against_one(lanes, t, p[ids[m]]);
    _mm_store_pd(res + 2 * m, r);
    hit[hits] = m;
    hits += _mm_movemask_pd(_mm_cmplt_pd(r, _mm_set1_pd(kNever))) != 0;
  }
  return hits;
}
#endif

}  // namespace granshear::simd_scan
