#pragma once
// Small fixed-size vector. The spatial dimension is a compile-time constant so that hard
// disks (d = 2) can follow; the engine and observables are written for kDim = 3.
#include <array>
#include <cmath>
#include <cstddef>

namespace granshear {

inline constexpr int kDim = 3;

struct Vec3 {
  double x = 0, y = 0, z = 0;

  constexpr double& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
  constexpr double operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }

  constexpr Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr Vec3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  friend constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
  friend constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
  friend constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
  friend constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
  friend constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

// Round to the nearest integer (ties to even, as nearbyint) for |x| < 2^51: inline and exact,
// with no libm call (the portable x86-64 baseline has no rounding instruction).
inline double round_nearest(double x) {
  constexpr double k = 0x1.8p52;
  return (x + k) - k;
}

constexpr double dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr double norm2(const Vec3& a) {
  return dot(a, a);
}
inline double norm(const Vec3& a) {
  return std::sqrt(norm2(a));
}
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Symmetric 3x3 tensor stored as xx, yy, zz, xy, xz, yz (accumulators for stress tensors).
struct Sym3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
  constexpr Sym3& operator+=(const Sym3& o) {
    xx += o.xx;
    yy += o.yy;
    zz += o.zz;
    xy += o.xy;
    xz += o.xz;
    yz += o.yz;
    return *this;
  }
  constexpr Sym3& operator-=(const Sym3& o) {
    xx -= o.xx;
    yy -= o.yy;
    zz -= o.zz;
    xy -= o.xy;
    xz -= o.xz;
    yz -= o.yz;
    return *this;
  }
  constexpr Sym3& operator*=(double s) {
    xx *= s;
    yy *= s;
    zz *= s;
    xy *= s;
    xz *= s;
    yz *= s;
    return *this;
  }
  friend constexpr Sym3 operator-(Sym3 a, const Sym3& b) { return a -= b; }
  friend constexpr Sym3 operator+(Sym3 a, const Sym3& b) { return a += b; }
  friend constexpr Sym3 operator*(double s, Sym3 a) { return a *= s; }
  constexpr double trace() const { return xx + yy + zz; }
  // Symmetrised outer product (a b^T + b a^T) / 2.
  static constexpr Sym3 outer(const Vec3& a, const Vec3& b) {
    return {a.x * b.x,
            a.y * b.y,
            a.z * b.z,
            0.5 * (a.x * b.y + a.y * b.x),
            0.5 * (a.x * b.z + a.z * b.x),
            0.5 * (a.y * b.z + a.z * b.y)};
  }
};

}  // namespace granshear
