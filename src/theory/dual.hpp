#pragma once
// Forward-mode automatic differentiation: a dual number carrying a value and N partial derivatives.
// Used to differentiate the Enskog coefficients with respect to density and temperature exactly
// (to rounding); finite differences appear only in the tests, as an oracle.
#include <array>
#include <cmath>

namespace granshear::theory {

template <int N>
struct Dual {
  double v = 0.0;             // value
  std::array<double, N> d{};  // partial derivatives

  constexpr Dual() = default;
  constexpr Dual(double value) : v(value) {}  // NOLINT: constants convert implicitly

  // The i-th independent variable, with value `value`.
  static constexpr Dual variable(double value, int i) {
    Dual x(value);
    x.d[static_cast<std::size_t>(i)] = 1.0;
    return x;
  }
};

inline constexpr double value_of(double x) {
  return x;
}
template <int N>
constexpr double value_of(const Dual<N>& x) {
  return x.v;
}

template <int N>
constexpr Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r(-a.v);
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}

template <int N>
constexpr Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v + b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <int N>
constexpr Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v - b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <int N>
constexpr Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v * b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <int N>
constexpr Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double inv = 1.0 / b.v;
  Dual<N> r(a.v * inv);
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}

// Mixed operations with plain doubles (templates do not deduce through the implicit conversion).
template <int N>
constexpr Dual<N> operator+(const Dual<N>& a, double b) {
  Dual<N> r = a;
  r.v += b;
  return r;
}
template <int N>
constexpr Dual<N> operator+(double a, const Dual<N>& b) {
  return b + a;
}
template <int N>
constexpr Dual<N> operator-(const Dual<N>& a, double b) {
  return a + (-b);
}
template <int N>
constexpr Dual<N> operator-(double a, const Dual<N>& b) {
  return (-b) + a;
}
template <int N>
constexpr Dual<N> operator*(const Dual<N>& a, double b) {
  Dual<N> r(a.v * b);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b;
  return r;
}
template <int N>
constexpr Dual<N> operator*(double a, const Dual<N>& b) {
  return b * a;
}
template <int N>
constexpr Dual<N> operator/(const Dual<N>& a, double b) {
  return a * (1.0 / b);
}
template <int N>
constexpr Dual<N> operator/(double a, const Dual<N>& b) {
  return Dual<N>(a) / b;
}

template <int N>
Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.v);
  Dual<N> r(s);
  const double f = 0.5 / s;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * f;
  return r;
}

}  // namespace granshear::theory
