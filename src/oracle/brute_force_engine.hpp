#pragma once
// The reference engine ("oracle"): slow, plainly written, and independent of the fast engine.
//
// It shares only plain data with the engine (Vec3, SystemState, the rules' parameter structs) and
// none of its physics: not the pair prediction, the collision, the boundary wrapping or the
// rebuild schedule. Everything here is written again from the textbook:
// - Spheres live in unfolded lab-frame coordinates and are never wrapped back into the cell.
//   The Lees-Edwards images of sphere j are r_j + (n_x L + n_y delta(t), n_y L, n_z L) with
//   velocity v_j + n_y a L x_hat, where delta(t) = delta0 + a L (t - t0) grows without bound (no
//   strain wraps) and t is the absolute time (no rebasing).
// - Every step tests every pair against the 27 images around the nearest one (n_y in
//   n_y0 + {-1, 0, 1}, and for each n_y the x and z images n_x0 + {-1, 0, 1}, n_z0 + {-1, 0, 1}),
//   solving |r + v tau|^2 = sigma^2 by the textbook root. Images outside that block start at
//   least 1.5 L - sigma away along one axis, so they cannot touch before (L - sigma) / v_max
//   (v_max: the pair's largest relative speed component over the block's rows): a root later
//   than that horizon is not trusted; time is then advanced by the horizon and the search redone.
// - The earliest contact is performed with v_i' = v_i - (1 + alpha)/2 (n.v_ij) n (equal masses),
//   n the unit vector from the touching image of j to i, and alpha from the rule written again
//   below (Restitution). Rough spheres (Roughness): the velocities of the two surfaces at the
//   contact point, v + w x arm, give the sliding velocity; its tangential part is reversed and
//   scaled by beta by a tangential impulse, and the spins change by the torques arm x impulse / I
//   (derived again in perform(); docs/rough-spheres.md).
// - Mixtures (Sizes): sphere i has diameter d_i and mass m_i; a pair touches at
//   (d_i + d_j)/2, which may grow as (d_i + d_j)/2 (1 + g (t - t_start)) (Lubachevsky-Stillinger
//   growth); the contact is the first root of |r + v tau| = s + s' tau at which the gap closes,
//   found from both roots of the quadratic; the impulse is the one of two bodies of reduced mass
//   m_i m_j / (m_i + m_j) whose gap closing speed is reversed and scaled by alpha.
// - Hard disks (dimension 2, docs/two-dimensions.md): the same plain physics in the x-y plane.
//   Every z and v_z must be 0 (checked at the start); the box has no z images (n_z = 0 only, 9
//   images per pair) and a collision's normal has no z component, so z and v_z stay 0.
// Cost O(27 N^2) per collision: for tests only. Comparison with the engine is done modulo the
// periodic images (difference_modulo_images); nothing is wrapped during the run.
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/vec.hpp"
#include "engine/system_state.hpp"
#include "rules/constant_alpha.hpp"
#include "rules/tc_model.hpp"
#include "rules/velocity_dependent_alpha.hpp"

namespace granshear::oracle {

inline constexpr double kNone = std::numeric_limits<double>::infinity();

// The coefficient of normal restitution, written again from the rules' definitions
// (src/rules/*.hpp); only their parameters are taken from the engine's rule structs.
struct Restitution {
  enum class Kind { kConstant, kTC, kVelocityDependent };
  Kind kind = Kind::kConstant;
  double alpha = 1.0;  // constant and TC: the inelastic value
  double tc = 0.0;     // TC: collisions within tc of a sphere's previous one are elastic
  double alpha0 = 1.0, v_ref = 1.0, power = 1.0, alpha_min = 0.0;  // velocity-dependent

  // normal_speed = |n.v_ij|; since_i, since_j = time since each sphere's previous collision.
  double operator()(double normal_speed, double since_i, double since_j) const {
    switch (kind) {
      case Kind::kConstant:
        return alpha;
      case Kind::kTC:
        if (since_i < tc) return 1.0;
        if (since_j < tc) return 1.0;
        return alpha;
      case Kind::kVelocityDependent: {
        double a = 1.0 - (1.0 - alpha0) * std::pow(normal_speed / v_ref, power);
        if (a < alpha_min) a = alpha_min;
        if (a > 1.0) a = 1.0;
        return a;
      }
    }
    return alpha;
  }
};

inline Restitution restitution_of(const ConstantAlpha& r) {
  Restitution o;
  o.kind = Restitution::Kind::kConstant;
  o.alpha = r.alpha;
  return o;
}
inline Restitution restitution_of(const TCModel& r) {
  Restitution o;
  o.kind = Restitution::Kind::kTC;
  o.alpha = r.alpha;
  o.tc = r.tc;
  return o;
}
inline Restitution restitution_of(const VelocityDependentAlpha& r) {
  Restitution o;
  o.kind = Restitution::Kind::kVelocityDependent;
  o.alpha0 = r.alpha0;
  o.v_ref = r.v_ref;
  o.power = r.power;
  o.alpha_min = r.alpha_min;
  return o;
}

// The sheared periodic box: side L, shear rate a, offset delta(t) = delta0 + a L (t - t0).
// Rough spheres, written again from the physics (docs/rough-spheres.md): each sphere also has an
// angular velocity w; the two surfaces at the contact point slide past each other with velocity
// g; the collision reverses and shrinks its normal part by alpha and its tangential part by beta.
// Only beta and the inertia factor q (I = q m sigma^2 / 4) are needed; enabled = false is the
// smooth model (no angular velocities at all).
struct Roughness {
  bool enabled = false;
  double beta = -1.0;
  double q = 0.4;
};

// Size-polydisperse spheres (empty vectors: all of diameter sigma and mass 1).
struct Sizes {
  std::vector<double> diameter, mass;
  double growth = 0;  // d_i(t) = d_i (1 + growth (t - t_start))
};

struct Box {
  double L = 1, a = 0, delta0 = 0, t0 = 0;
  double offset(double t) const { return delta0 + a * L * (t - t0); }
};

// One image of sphere j: shifted by (nx L + ny delta(t), ny L, nz L), moving with + ny a L in x.
struct Image {
  int nx = 0, ny = 0, nz = 0;
  friend bool operator==(const Image&, const Image&) = default;
};

// Separation r_i - r_j' and relative velocity v_i - v_j' of sphere i and image n of sphere j,
// from their unfolded positions at the common time t.
inline void relative_to_image(const Vec3& ri, const Vec3& vi, const Vec3& rj, const Vec3& vj,
                              const Box& box, double t, const Image& n, Vec3& dr, Vec3& dv) {
  const double L = box.L;
  dr.x = ri.x - rj.x - n.nx * L - n.ny * box.offset(t);
  dr.y = ri.y - rj.y - n.ny * L;
  dr.z = ri.z - rj.z - n.nz * L;
  dv.x = vi.x - vj.x - n.ny * box.a * L;
  dv.y = vi.y - vj.y;
  dv.z = vi.z - vj.z;
}

// Earliest tau >= 0 at which |dr + dv tau| = sigma while approaching; kNone if never.
// A tau^2 + 2 B tau + C = 0 with A = |dv|^2, B = dr.dv, C = |dr|^2 - sigma^2; an approaching
// pair has B < 0 and touches at the smaller root (-B - sqrt(B^2 - A C)) / A. Its round-off is
// about eps |B| / A, i.e. eps times the time to cover the separation, whatever the cancellation.
// A pair found overlapping by round-off (C <= 0) that approaches collides at once (tau = 0).
// With a contact distance s + rate tau growing (rate > 0): the smallest root tau >= 0 of
// |r + v tau|^2 = (s + rate tau)^2 at which the gap closes (the derivative of
// |r + v tau|^2 - (s + rate tau)^2 is negative there), or 0 for a closing overlapped pair.
inline double growing_contact_root(const Vec3& dr, const Vec3& dv, double s, double rate) {
  const double A = dot(dv, dv) - rate * rate;
  const double B = dot(dr, dv) - s * rate;
  const double C = dot(dr, dr) - s * s;
  if (C <= 0 && B < 0) return 0.0;
  double roots[2];
  int nr = 0;
  if (A == 0) {
    if (B != 0) roots[nr++] = -C / (2 * B);
  } else {
    const double D = B * B - A * C;
    if (D < 0) return kNone;
    const double sq = std::sqrt(D);
    roots[nr++] = (-B - sq) / A;
    roots[nr++] = (-B + sq) / A;
  }
  double best = kNone;
  for (int k = 0; k < nr; ++k) {
    const double tau = roots[k];
    const double slope = A * tau + B;  // half the derivative at the root
    if (tau >= 0 && slope < 0 && tau < best) best = tau;
  }
  return best;
}

inline double contact_root(const Vec3& dr, const Vec3& dv, double sigma) {
  const double A = dot(dv, dv);
  const double B = dot(dr, dv);
  const double C = dot(dr, dr) - sigma * sigma;
  if (!(B < 0)) return kNone;  // receding, tangential or at rest: the distance cannot shrink
  const double D = B * B - A * C;
  if (D < 0) return kNone;  // the straight flights miss
  const double tau = (-B - std::sqrt(D)) / A;
  return tau > 0 ? tau : 0.0;
}

// The earliest contact of sphere i with any image of sphere j, trusted up to `horizon`.
struct PairContact {
  double tau = kNone;      // from the current time; kNone: none in the block
  Image image;             // the image of j that i touches
  double horizon = kNone;  // no image outside the searched block can touch before this
};

inline PairContact earliest_contact(const Vec3& ri, const Vec3& vi, const Vec3& rj, const Vec3& vj,
                                    const Box& box, double t, double sigma, double rate = 0,
                                    int dimension = 3) {
  const double L = box.L;
  PairContact best;
  double vmax = std::fmax(std::fabs(vi.y - vj.y), std::fabs(vi.z - vj.z));
  const int ny0 = static_cast<int>(std::lround((ri.y - rj.y) / L));
  const int nz0 = static_cast<int>(std::lround((ri.z - rj.z) / L));
  for (int ny = ny0 - 1; ny <= ny0 + 1; ++ny) {
    const int nx0 = static_cast<int>(std::lround((ri.x - rj.x - ny * box.offset(t)) / L));
    vmax = std::fmax(vmax, std::fabs(vi.x - vj.x - ny * box.a * L));
    for (int nx = nx0 - 1; nx <= nx0 + 1; ++nx) {
      const int nz_lo = dimension == 2 ? 0 : nz0 - 1, nz_hi = dimension == 2 ? 0 : nz0 + 1;
      for (int nz = nz_lo; nz <= nz_hi; ++nz) {
        const Image n{nx, ny, nz};
        Vec3 dr, dv;
        relative_to_image(ri, vi, rj, vj, box, t, n, dr, dv);
        const double tau =
            rate > 0 ? growing_contact_root(dr, dv, sigma, rate) : contact_root(dr, dv, sigma);
        if (tau < best.tau) {
          best.tau = tau;
          best.image = n;
        }
      }
    }
  }
  // A growing contact distance shortens the horizon: the distance to cover is L - sigma and the
  // approach speed at most vmax + rate.
  best.horizon = vmax + rate > 0 ? (L - sigma) / (vmax + rate) : kNone;
  return best;
}

// The difference between an unfolded sphere (the oracle's) and a primary-cell position and
// velocity of the same sphere at the same time t, taken modulo the Lees-Edwards images: the y
// image ny is the nearest one (it shifts x by ny delta(t) and v_x by ny a L), then x and z are
// reduced modulo L. ny and nz are the net boundary crossings between the two.
struct ImageDifference {
  Vec3 dr, dv;
  int ny = 0, nz = 0;
};
inline ImageDifference difference_modulo_images(const Vec3& r_unfolded, const Vec3& v_unfolded,
                                                const Vec3& r_cell, const Vec3& v_cell,
                                                const Box& box, double t) {
  const double L = box.L;
  ImageDifference d;
  d.dr = r_unfolded - r_cell;
  d.dv = v_unfolded - v_cell;
  d.ny = static_cast<int>(std::lround(d.dr.y / L));
  d.dr.y -= d.ny * L;
  d.dr.x -= d.ny * box.offset(t);
  d.dv.x -= d.ny * box.a * L;
  d.dr.x -= L * std::round(d.dr.x / L);
  d.nz = static_cast<int>(std::lround(d.dr.z / L));
  d.dr.z -= d.nz * L;
  return d;
}

// One performed collision.
struct Collision {
  std::int32_t i = -1, j = -1;  // i < j
  double time = 0;              // absolute
  Image image;                  // the image of j that i touched
  double alpha = 1;             // restitution used
  double loss = 0;              // kinetic energy lost, (1 - alpha^2) (n.v_ij)^2 / 4 (+ rough)
};

class BruteForceOracle {
 public:
  // Starts from s as given: positions are taken as unfolded coordinates at s.time, the offset
  // is delta0 = s.strain L (any value), and s.last_collision (if present) feeds the TC rule.
  BruteForceOracle(const SystemState& s, const Restitution& rule, double sigma = 1.0,
                   const Roughness& rough = {}, int dimension = 3, const Sizes& sizes = {})
      : rule_(rule), sigma_(sigma), rough_(rough), dimension_(dimension), sizes_(sizes) {
    if (dimension != 2 && dimension != 3) {
      throw std::invalid_argument("oracle: dimension must be 2 or 3, got " +
                                  std::to_string(dimension));
    }
    if (dimension == 2 && rough.enabled) {
      throw std::invalid_argument("oracle: rough grains are spheres (dimension 3)");
    }
    if (dimension == 2 && !sizes.diameter.empty()) {
      throw std::invalid_argument("oracle: mixtures are spheres (dimension 3)");
    }
    const std::size_t n = s.size();
    if (n < 2)
      throw std::invalid_argument("oracle: need at least 2 spheres, got " + std::to_string(n));
    if (s.v.size() != n) throw std::invalid_argument("oracle: positions and velocities differ");
    if (!(sigma > 0)) throw std::invalid_argument("oracle: sigma must be positive");
    if (!(s.L > 2 * sigma)) {
      throw std::invalid_argument("oracle: box side L = " + std::to_string(s.L) +
                                  " must exceed 2 sigma = " + std::to_string(2 * sigma));
    }
    if (!sizes_.diameter.empty() || !sizes_.mass.empty()) {
      if (sizes_.diameter.size() != n || sizes_.mass.size() != n)
        throw std::invalid_argument("oracle: need a diameter and a mass per sphere");
      for (std::size_t i = 0; i < n; ++i) {
        if (!(sizes_.diameter[i] > 0) || !(sizes_.mass[i] > 0))
          throw std::invalid_argument("oracle: diameters and masses must be positive");
        if (!(s.L > 2 * sizes_.diameter[i]))
          throw std::invalid_argument("oracle: box side must exceed twice every diameter");
      }
      mixture_ = true;
    }
    t_start_ = s.time;
    box_ = Box{s.L, s.shear_rate, s.strain * s.L, s.time};
    t_ = s.time;
    r_ = s.r;
    v_ = s.v;
    if (dimension == 2) {
      for (std::size_t i = 0; i < n; ++i) {
        if (s.r[i].z != 0 || s.v[i].z != 0) {
          throw std::invalid_argument("oracle: disk " + std::to_string(i) +
                                      " is not in the plane z = 0");
        }
      }
    }
    t_ref_.assign(n, s.time);
    last_.assign(n, -kNone);
    if (s.last_collision.size() == n) last_ = s.last_collision;
    count_.assign(n, 0);
    now_.resize(n);
    if (rough_.enabled) {
      w_.assign(n, Vec3{});
      if (s.omega.size() == n) w_ = s.omega;
    }
  }

  // Advance to the next collision and perform it. False if none happens before t_limit
  // (absolute; the clock then stands at or after it) or none will ever happen.
  bool next_collision(Collision& c, double t_limit = kNone) {
    const std::int32_t n = static_cast<std::int32_t>(r_.size());
    for (;;) {
      for (std::int32_t i = 0; i < n; ++i) now_[i] = position(i);
      double best = kNone, horizon = kNone;
      std::int32_t bi = -1, bj = -1;
      Image bimg;
      for (std::int32_t i = 0; i < n; ++i) {
        for (std::int32_t j = i + 1; j < n; ++j) {
          const PairContact pc =
              earliest_contact(now_[i], v_[i], now_[j], v_[j], box_, t_, contact_distance(i, j),
                               contact_rate(i, j), dimension_);
          if (pc.horizon < horizon) horizon = pc.horizon;
          if (pc.tau < best) {  // strict: ties keep the lexicographically first pair
            best = pc.tau;
            bi = i;
            bj = j;
            bimg = pc.image;
          }
        }
      }
      if (best == kNone && horizon == kNone) return false;  // nothing moves relative to anything
      if (best > horizon) {  // not trusted: step to the horizon and search again
        t_ += horizon;
        if (t_ >= t_limit) return false;
        continue;
      }
      if (t_ + best > t_limit) {
        t_ = t_limit;
        return false;
      }
      t_ += best;
      c = perform(bi, bj, bimg);
      return true;
    }
  }

  double time() const { return t_; }
  std::size_t size() const { return r_.size(); }
  std::uint64_t collisions() const { return collisions_; }
  std::uint64_t count(std::size_t i) const { return count_[i]; }
  double energy_loss() const { return energy_loss_; }
  const Box& box() const { return box_; }
  // Unfolded lab-frame position and velocity of sphere i at the current time.
  Vec3 position(std::size_t i) const { return r_[i] + v_[i] * (t_ - t_ref_[i]); }
  const Vec3& velocity(std::size_t i) const { return v_[i]; }
  // Angular velocity (rough spheres; zero for smooth ones) and the moment of inertia.
  Vec3 spin(std::size_t i) const { return rough_.enabled ? w_[i] : Vec3{}; }
  double inertia() const { return rough_.q * sigma_ * sigma_ / 4; }
  int dimension() const { return dimension_; }
  double rotational_energy() const {
    double e = 0;
    for (const Vec3& w : w_) e += 0.5 * inertia() * dot(w, w);
    return e;
  }
  // Total kinetic energy in the lab frame of the unfolded coordinates.
  double kinetic_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < v_.size(); ++i) e += 0.5 * mass(i) * dot(v_[i], v_[i]);
    return e;
  }
  double mass(std::size_t i) const { return mixture_ ? sizes_.mass[i] : 1.0; }
  // Diameter of sphere i now.
  double diameter(std::size_t i) const {
    return mixture_ ? sizes_.diameter[i] * (1.0 + sizes_.growth * (t_ - t_start_)) : sigma_;
  }
  // Contact distance of i and j now, and how fast it grows.
  double contact_distance(std::size_t i, std::size_t j) const {
    return mixture_ ? 0.5 * (diameter(i) + diameter(j)) : sigma_;
  }
  double contact_rate(std::size_t i, std::size_t j) const {
    return mixture_ ? 0.5 * (sizes_.diameter[i] + sizes_.diameter[j]) * sizes_.growth : 0.0;
  }

 private:
  Collision perform(std::int32_t i, std::int32_t j, const Image& img) {
    r_[i] = position(i);
    r_[j] = position(j);
    t_ref_[i] = t_ref_[j] = t_;
    Vec3 dr, dv;
    relative_to_image(r_[i], v_[i], r_[j], v_[j], box_, t_, img, dr, dv);
    const Vec3 nhat = dr * (1.0 / std::sqrt(dot(dr, dr)));
    const double u = dot(nhat, dv);  // < 0: approaching
    if (mixture_) {
      // The gap closes at w = u - (growth of the contact distance); the impulse J n on i and
      // -J n on j changes w by J (1/m_i + 1/m_j); w' = -alpha w.
      const double w = u - contact_rate(i, j);
      const double alpha = rule_(std::fabs(w), t_ - last_[i], t_ - last_[j]);
      const double mi = sizes_.mass[i], mj = sizes_.mass[j];
      const double J = -(1.0 + alpha) * w / (1.0 / mi + 1.0 / mj);
      // The energy lost, in the frame where j's touching image moves with v_i - dv (across a
      // sheared boundary it moves at v_j + n_y a L x_hat).
      Vec3 vi = v_[i], vj = v_[i] - dv;
      const double e0 = 0.5 * mi * dot(vi, vi) + 0.5 * mj * dot(vj, vj);
      vi += nhat * (J / mi);
      vj -= nhat * (J / mj);
      const double e1 = 0.5 * mi * dot(vi, vi) + 0.5 * mj * dot(vj, vj);
      v_[i] += nhat * (J / mi);
      v_[j] -= nhat * (J / mj);
      return record(i, j, img, alpha, e0 - e1);
    }
    const double alpha = rule_(std::fabs(u), t_ - last_[i], t_ - last_[j]);
    Vec3 J = nhat * (-0.5 * (1.0 + alpha) * u);  // momentum given to i
    double rough_loss = 0;
    if (rough_.enabled) {
      // Contact point: r_i - (sigma/2) n on i, r_j + (sigma/2) n on j. Velocity of each
      // sphere's surface there: v + w x (point - centre).
      const Vec3 arm_i = nhat * (-0.5 * sigma_), arm_j = nhat * (0.5 * sigma_);
      const Vec3 surface_i = v_[i] + cross_product(w_[i], arm_i);
      const Vec3 surface_j = v_[j] + cross_product(w_[j], arm_j);
      // dv - (v_i - v_j) is the image's velocity shift (a L along x per y image).
      const Vec3 g = surface_i - surface_j + (dv - (v_[i] - v_[j]));
      const Vec3 g_tan = g - nhat * dot(nhat, g);
      // The tangential impulse P changes g_t by 2 P (translation, reduced mass 1/2) plus
      // 2 P / q (rotation: each sphere's surface moves by (sigma/2)^2 P / I = P / q), so
      // g_t' = -beta g_t needs P = -(1 + beta) g_t q / (2 (1 + q)).
      const double q = rough_.q;
      const Vec3 P = g_tan * (-(1.0 + rough_.beta) * q / (2.0 * (1.0 + q)));
      J += P;
      // Torques of the contact forces: arm x force, over the moment of inertia.
      w_[i] += cross_product(arm_i, J) * (1.0 / inertia());
      w_[j] += cross_product(arm_j, J * -1.0) * (1.0 / inertia());
      // Tangential energy lost: (effective mass q / (2 (1 + q))) (1 - beta^2) |g_t|^2 / 2.
      rough_loss =
          0.5 * (q / (2.0 * (1.0 + q))) * (1.0 - rough_.beta * rough_.beta) * dot(g_tan, g_tan);
    }
    v_[i] += J;
    v_[j] -= J;
    return record(i, j, img, alpha, 0.25 * (1.0 - alpha * alpha) * u * u + rough_loss);
  }

  Collision record(std::int32_t i, std::int32_t j, const Image& img, double alpha, double loss) {
    last_[i] = last_[j] = t_;
    ++count_[i];
    ++count_[j];
    ++collisions_;
    Collision c;
    c.i = i;
    c.j = j;
    c.time = t_;
    c.image = img;
    c.alpha = alpha;
    c.loss = loss;
    energy_loss_ += c.loss;
    return c;
  }

  static Vec3 cross_product(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  }

  Restitution rule_;
  double sigma_ = 1;
  Roughness rough_;
  int dimension_ = 3;
  Sizes sizes_;
  bool mixture_ = false;
  double t_start_ = 0;
  std::vector<Vec3> w_;  // angular velocities (rough only)
  Box box_;
  double t_ = 0, energy_loss_ = 0;
  std::uint64_t collisions_ = 0;
  std::vector<Vec3> r_, v_, now_;  // r_ at t_ref_ (each sphere's last collision)
  std::vector<double> t_ref_, last_;
  std::vector<std::uint64_t> count_;
};

}  // namespace granshear::oracle
