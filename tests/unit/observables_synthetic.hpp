#pragma once
// Synthetic inputs shared by the observables unit tests (header only; not a test executable).
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "core/snapshot.hpp"

namespace granshear::observables::testing {

// N particles uniform in the cell, peculiar velocities Maxwellian at temperature T (optionally
// with the total peculiar momentum removed, as in engine states), lab velocities v = V + a y x_hat.
inline Snapshot maxwellian_snapshot(std::size_t N, double L, double T, double a, std::uint64_t seed,
                                    bool zero_momentum = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-0.5 * L, 0.5 * L);
  std::normal_distribution<double> G(0.0, std::sqrt(T));
  Snapshot s;
  s.L = L;
  s.shear_rate = a;
  s.r.resize(N);
  s.v.resize(N);
  s.image.assign(N, {0, 0, 0});
  Vec3 P;
  for (std::size_t i = 0; i < N; ++i) {
    s.r[i] = {U(rng), U(rng), U(rng)};
    s.v[i] = {G(rng), G(rng), G(rng)};
    P += s.v[i];
  }
  if (zero_momentum) {
    for (auto& v : s.v) v -= (1.0 / static_cast<double>(N)) * P;
  }
  for (std::size_t i = 0; i < N; ++i) s.v[i].x += a * s.r[i].y;
  return s;
}

// Complex AR(1) (discretised complex Ornstein-Uhlenbeck) with stationary E|A|^2 = sigma2 and
// autocorrelation <A(t + l dt) conj A(t)> = sigma2 exp((-gamma + i omega) l dt).
inline std::vector<std::complex<double>> complex_ou(std::size_t n, double gamma, double omega,
                                                    double dt, double sigma2, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0.0, 1.0);
  const std::complex<double> phi = std::exp(std::complex<double>(-gamma * dt, omega * dt));
  const double drive = std::sqrt(sigma2 * (1.0 - std::norm(phi)) / 2.0);
  std::vector<std::complex<double>> a(n);
  std::complex<double> x{G(rng) * std::sqrt(sigma2 / 2), G(rng) * std::sqrt(sigma2 / 2)};
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = x;
    x = phi * x + drive * std::complex<double>(G(rng), G(rng));
  }
  return a;
}

}  // namespace granshear::observables::testing
