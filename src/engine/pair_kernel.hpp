#pragma once
// The fast engine's pair test: bit for bit the same function as predict_pair(),
// written for the hot loop.
// - Branch-free: every case of contact_time() is computed and the answer selected, so a batch of
//   candidates runs without mispredictions and their record loads overlap.
// - Specialised for the unsheared cube (a = 0, no offset): the Lees-Edwards terms vanish, so the
//   y and x images are plain periodic ones.
// - A variant for a sphere already at the reference time (just collided) skips its advance,
//   and one tests a third sphere against both members of a colliding pair, sharing its advance.
// Why these give identical results: IEEE arithmetic is deterministic and the operations below are
// the same operations in the same order as predict_pair(), except that (i) x + 0 * v replaces x
// (exact up to the sign of a zero), (ii) terms that are exactly +-0 without shear are dropped,
// (iii) max and the case analysis become selects. A zero's sign never changes the result:
// contact_time() only looks at b >= 0, squares and sums with non-zero terms. Checked against
// predict_pair() in tests/unit/engine_pair_kernel_test.cpp.
#include <algorithm>
#include <cmath>

#include "core/lees_edwards.hpp"
#include "engine/pair_prediction.hpp"
#include "engine/particle.hpp"
#include "engine/simd.hpp"

namespace granshear {

template <bool Sheared>
struct PairKernel {
  double L = 1, inv_L = 1, gamma0 = 0, shear_rate = 0, image_velocity = 0, sigma2 = 1;

  static PairKernel make(const LeesEdwards& le, double inv_L, double sigma2) {
    return {le.L, inv_L, le.gamma0, le.shear_rate, le.image_velocity(), sigma2};
  }

  // contact_time() + ref, branch-free. Same value as ref + contact_time(dr, dv, sigma2).
  static double contact(double dx, double dy, double dz, double dvx, double dvy, double dvz,
                        double ref, double sigma2) {
    const double b = dx * dvx + dy * dvy + dz * dvz;
    const double gap = (dx * dx + dy * dy + dz * dz) - sigma2;
    const double disc = b * b - (dvx * dvx + dvy * dvy + dvz * dvz) * gap;
#if GRANSHEAR_SSE2
    // Selects as masks (a compiler turns ?: on doubles into unpredictable branches).
    const __m128d zero = _mm_setzero_pd();
    const __m128d vb = _mm_set_sd(b), vgap = _mm_set_sd(gap), vdisc = _mm_set_sd(disc);
    const __m128d sq = _mm_sqrt_sd(zero, _mm_max_sd(vdisc, zero));
    const __m128d nb = _mm_xor_pd(vb, _mm_set_sd(-0.0));  // -b, exactly
    const __m128d tc = _mm_div_sd(vgap, _mm_add_sd(nb, sq));
    const __m128d ct = _mm_andnot_pd(_mm_cmple_sd(vgap, zero), tc);  // gap <= 0: +0
    const __m128d t = _mm_add_sd(_mm_set_sd(ref), ct);
    // disc < 0 implies gap > 0, so this is contact_time()'s case analysis.
    const __m128d never = _mm_or_pd(_mm_cmpge_sd(vb, zero), _mm_cmplt_sd(vdisc, zero));
    const __m128d r = _mm_or_pd(_mm_and_pd(never, _mm_set_sd(kNever)), _mm_andnot_pd(never, t));
    return _mm_cvtsd_f64(r);
#else
    const double sq = std::sqrt(disc > 0 ? disc : 0.0);
    const double tc = gap / (-b + sq);
    const double ct = gap <= 0 ? 0.0 : tc;
    const bool never = (b >= 0) | (disc < 0);
    return never ? kNever : ref + ct;
#endif
  }

  // Minimum image of (dx, dy, dz), (dvx) at reference time ref (minimum_image() in
  // lees_edwards.hpp).
  void image(double& dx, double& dy, double& dz, double& dvx, double ref) const {
    if constexpr (Sheared) {
      const double gamma = gamma0 + shear_rate * ref;
      const double ny = round_nearest(dy * inv_L);
      dy -= ny * L;
      dx -= ny * gamma * L;
      dvx -= ny * image_velocity;
      dx -= L * round_nearest((dx - gamma * dy) * inv_L);
    } else {
      dy -= round_nearest(dy * inv_L) * L;
      dx -= L * round_nearest(dx * inv_L);
    }
    dz -= L * round_nearest(dz * inv_L);
  }

  // predict_pair(a, b): both records at their own local times.
  double operator()(const Particle& a, const Particle& b) const {
    const double ref = a.t < b.t ? b.t : a.t;  // std::max(a.t, b.t)
    const double ta = ref - a.t, tb = ref - b.t;
    double dx = (a.r.x + a.v.x * ta) - (b.r.x + b.v.x * tb);
    double dy = (a.r.y + a.v.y * ta) - (b.r.y + b.v.y * tb);
    double dz = (a.r.z + a.v.z * ta) - (b.r.z + b.v.z * tb);
    double dvx = a.v.x - b.v.x;
    const double dvy = a.v.y - b.v.y, dvz = a.v.z - b.v.z;
    image(dx, dy, dz, dvx, ref);
    return contact(dx, dy, dz, dvx, dvy, dvz, ref, sigma2);
  }

  // predict_pair(a, b) when a is at time ref >= b.t (a.t == ref).
  double at(const Particle& a, double ref, const Particle& b) const {
    const double tb = ref - b.t;
    double dx = a.r.x - (b.r.x + b.v.x * tb);
    double dy = a.r.y - (b.r.y + b.v.y * tb);
    double dz = a.r.z - (b.r.z + b.v.z * tb);
    double dvx = a.v.x - b.v.x;
    const double dvy = a.v.y - b.v.y, dvz = a.v.z - b.v.z;
    image(dx, dy, dz, dvx, ref);
    return contact(dx, dy, dz, dvx, dvy, dvz, ref, sigma2);
  }

  // predict_pair(a, c) and predict_pair(b, c) when a and b are both at time ref >= c.t.
  void two(const Particle& a, const Particle& b, double ref, const Particle& c, double& ta,
           double& tb) const {
    const double dt = ref - c.t;
    const double cx = c.r.x + c.v.x * dt, cy = c.r.y + c.v.y * dt, cz = c.r.z + c.v.z * dt;
    double ax = a.r.x - cx, ay = a.r.y - cy, az = a.r.z - cz, avx = a.v.x - c.v.x;
    double bx = b.r.x - cx, by = b.r.y - cy, bz = b.r.z - cz, bvx = b.v.x - c.v.x;
    image(ax, ay, az, avx, ref);
    image(bx, by, bz, bvx, ref);
    ta = contact(ax, ay, az, avx, a.v.y - c.v.y, a.v.z - c.v.z, ref, sigma2);
    tb = contact(bx, by, bz, bvx, b.v.y - c.v.y, b.v.z - c.v.z, ref, sigma2);
  }

#if GRANSHEAR_SSE2
  // Two lanes at once (SSE2, the x86-64 baseline): each lane performs exactly the scalar
  // operations above, so each lane's result is bit for bit the scalar one.
  static __m128d round2(__m128d x) {
    const __m128d k = _mm_set1_pd(0x1.8p52);
    return _mm_sub_pd(_mm_add_pd(x, k), k);  // round_nearest()
  }
  void image2(__m128d& dx, __m128d& dy, __m128d& dz, __m128d& dvx, __m128d ref) const {
    const __m128d vL = _mm_set1_pd(L), vinv = _mm_set1_pd(inv_L);
    if constexpr (Sheared) {
      const __m128d gamma =
          _mm_add_pd(_mm_set1_pd(gamma0), _mm_mul_pd(_mm_set1_pd(shear_rate), ref));
      const __m128d ny = round2(_mm_mul_pd(dy, vinv));
      dy = _mm_sub_pd(dy, _mm_mul_pd(ny, vL));
      dx = _mm_sub_pd(dx, _mm_mul_pd(_mm_mul_pd(ny, gamma), vL));
      dvx = _mm_sub_pd(dvx, _mm_mul_pd(ny, _mm_set1_pd(image_velocity)));
      dx = _mm_sub_pd(
          dx, _mm_mul_pd(vL, round2(_mm_mul_pd(_mm_sub_pd(dx, _mm_mul_pd(gamma, dy)), vinv))));
    } else {
      dy = _mm_sub_pd(dy, _mm_mul_pd(round2(_mm_mul_pd(dy, vinv)), vL));
      dx = _mm_sub_pd(dx, _mm_mul_pd(vL, round2(_mm_mul_pd(dx, vinv))));
    }
    dz = _mm_sub_pd(dz, _mm_mul_pd(vL, round2(_mm_mul_pd(dz, vinv))));
  }
  __m128d contact2(__m128d dx, __m128d dy, __m128d dz, __m128d dvx, __m128d dvy, __m128d dvz,
                   __m128d ref) const {
    const __m128d zero = _mm_setzero_pd();
    const __m128d b =
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dvx), _mm_mul_pd(dy, dvy)), _mm_mul_pd(dz, dvz));
    const __m128d gap = _mm_sub_pd(
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz)),
        _mm_set1_pd(sigma2));
    const __m128d v2 =
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(dvx, dvx), _mm_mul_pd(dvy, dvy)), _mm_mul_pd(dvz, dvz));
    const __m128d disc = _mm_sub_pd(_mm_mul_pd(b, b), _mm_mul_pd(v2, gap));
    const __m128d sq = _mm_sqrt_pd(_mm_max_pd(disc, zero));
    const __m128d nb = _mm_xor_pd(b, _mm_set1_pd(-0.0));
    const __m128d tc = _mm_div_pd(gap, _mm_add_pd(nb, sq));
    const __m128d ct = _mm_andnot_pd(_mm_cmple_pd(gap, zero), tc);
    const __m128d t = _mm_add_pd(ref, ct);
    const __m128d never = _mm_or_pd(_mm_cmpge_pd(b, zero), _mm_cmplt_pd(disc, zero));
    return _mm_or_pd(_mm_and_pd(never, _mm_set1_pd(kNever)), _mm_andnot_pd(never, t));
  }

  // The two spheres (a, b) of a collision at time ref, loaded as lanes 0 and 1, to be tested
  // against third spheres with pair_against_one().
  struct PairLanes {
    __m128d rx, ry, rz, vx, vy, vz, ref;
  };
  static PairLanes pair_lanes(const Particle& a, const Particle& b, double ref) {
    return {_mm_set_pd(b.r.x, a.r.x), _mm_set_pd(b.r.y, a.r.y), _mm_set_pd(b.r.z, a.r.z),
            _mm_set_pd(b.v.x, a.v.x), _mm_set_pd(b.v.y, a.v.y), _mm_set_pd(b.v.z, a.v.z),
            _mm_set1_pd(ref)};
  }
  // two(a, b, ref, c) in lanes: (a, c) in lane 0, (b, c) in lane 1.
  __m128d pair_against_one(const PairLanes& P, double ref, const Particle& c) const {
    const double dt = ref - c.t;
    const __m128d cx = _mm_set1_pd(c.r.x + c.v.x * dt), cy = _mm_set1_pd(c.r.y + c.v.y * dt),
                  cz = _mm_set1_pd(c.r.z + c.v.z * dt);
    __m128d dx = _mm_sub_pd(P.rx, cx), dy = _mm_sub_pd(P.ry, cy), dz = _mm_sub_pd(P.rz, cz);
    __m128d dvx = _mm_sub_pd(P.vx, _mm_set1_pd(c.v.x));
    const __m128d dvy = _mm_sub_pd(P.vy, _mm_set1_pd(c.v.y)),
                  dvz = _mm_sub_pd(P.vz, _mm_set1_pd(c.v.z));
    image2(dx, dy, dz, dvx, P.ref);
    return contact2(dx, dy, dz, dvx, dvy, dvz, P.ref);
  }

  // predict_pair(a, c) and predict_pair(a, d): lanes (a, c) and (a, d), any local times.
  __m128d one_against_two(const Particle& a, const Particle& c, const Particle& d) const {
    const __m128d at = _mm_set1_pd(a.t), ot = _mm_set_pd(d.t, c.t);
    const __m128d ref = _mm_max_pd(ot, at);  // std::max(a.t, o.t): o.t if a.t < o.t, else a.t
    const __m128d ta = _mm_sub_pd(ref, at), to = _mm_sub_pd(ref, ot);
    auto adv = [](double r, double v, __m128d dt) {
      return _mm_add_pd(_mm_set1_pd(r), _mm_mul_pd(_mm_set1_pd(v), dt));
    };
    auto adv2 = [](double rc, double rd, double vc, double vd, __m128d dt) {
      return _mm_add_pd(_mm_set_pd(rd, rc), _mm_mul_pd(_mm_set_pd(vd, vc), dt));
    };
    __m128d dx = _mm_sub_pd(adv(a.r.x, a.v.x, ta), adv2(c.r.x, d.r.x, c.v.x, d.v.x, to));
    __m128d dy = _mm_sub_pd(adv(a.r.y, a.v.y, ta), adv2(c.r.y, d.r.y, c.v.y, d.v.y, to));
    __m128d dz = _mm_sub_pd(adv(a.r.z, a.v.z, ta), adv2(c.r.z, d.r.z, c.v.z, d.v.z, to));
    __m128d dvx = _mm_sub_pd(_mm_set1_pd(a.v.x), _mm_set_pd(d.v.x, c.v.x));
    const __m128d dvy = _mm_sub_pd(_mm_set1_pd(a.v.y), _mm_set_pd(d.v.y, c.v.y));
    const __m128d dvz = _mm_sub_pd(_mm_set1_pd(a.v.z), _mm_set_pd(d.v.z, c.v.z));
    image2(dx, dy, dz, dvx, ref);
    return contact2(dx, dy, dz, dvx, dvy, dvz, ref);
  }
#endif
};

}  // namespace granshear
