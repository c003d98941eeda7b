#include "observables/sine_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace granshear::observables {

namespace {

// Accumulates the normal equations of the basis (sin, cos, 1) point by point.
struct SineNormalEquations {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  void add(double s, double c, double f) {
    const Eigen::Vector3d b(s, c, 1.0);
    M.noalias() += b * b.transpose();
    rhs += f * b;
    ++n;
  }
};

template <class Point>
SineFit solve(std::size_t n, double k, bool with_offset, Point point) {
  SineNormalEquations ne;
  for (std::size_t i = 0; i < n; ++i) {
    double z, f;
    point(i, z, f);
    ne.add(std::sin(k * z), std::cos(k * z), f);
  }
  SineFit out;
  out.n_points = n;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  if (with_offset) {
    if (n < 3) return out;
    Eigen::LDLT<Eigen::Matrix3d> ldlt(ne.M);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return out;
    b = ldlt.solve(ne.rhs);
  } else {
    if (n < 2) return out;
    const Eigen::Matrix2d M2 = ne.M.topLeftCorner<2, 2>();
    Eigen::LDLT<Eigen::Matrix2d> ldlt(M2);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return out;
    b.head<2>() = ldlt.solve(ne.rhs.head<2>());
  }
  // Second pass for the residual (accurate even when the fit is exact).
  double rss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double z, f;
    point(i, z, f);
    const double e = f - (b[0] * std::sin(k * z) + b[1] * std::cos(k * z) + b[2]);
    rss += e * e;
  }
  out.ok = true;
  out.A = std::hypot(b[0], b[1]);
  out.phi = std::atan2(b[1], b[0]);
  out.c = b[2];
  out.residual_rms = std::sqrt(rss / static_cast<double>(n));
  return out;
}

}  // namespace

SineFit fit_sine(std::span<const double> z, std::span<const double> f, double L, int m,
                 bool with_offset) {
  const std::size_t n = std::min(z.size(), f.size());
  const double k = 2.0 * std::numbers::pi * m / L;
  return solve(n, k, with_offset, [&](std::size_t i, double& zi, double& fi) {
    zi = z[i];
    fi = f[i];
  });
}

SineFit fit_peculiar_vx_vs_z(const Snapshot& s, int m, bool with_offset) {
  const double k = 2.0 * std::numbers::pi * m / s.L;
  return solve(s.size(), k, with_offset, [&](std::size_t i, double& zi, double& fi) {
    zi = s.r[i].z;
    fi = s.peculiar(i).x;
  });
}

}  // namespace granshear::observables
