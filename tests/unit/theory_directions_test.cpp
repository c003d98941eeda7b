// The linearised hydrodynamics for every stationary wavevector k = (0, k_y, k_z) (d = 3) and for
// k along y in d = 2 (docs/theory.md section 3b): theta = 0 reproduces the k-along-z operator
// exactly; the nonlinear balance equations, written out here for fields that depend on
// xi = k_hat . r only and differentiated numerically in the amplitude, give M(k_y, k_z) (an
// independent check of the new couplings: perturbed shear stress, perturbed viscous heating,
// shear of the longitudinal velocity); the spectrum's symmetries and limits; the closed-form
// k_c(theta) against the eigenvalue crossing; the box modes.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/spectrum.hpp"
#include "theory/stability.hpp"
#include "theory/uniform_shear.hpp"

namespace th = granshear::theory;
using cd = std::complex<double>;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kGrid = 16;
using Field1D = std::array<double, kGrid>;

// Spectral derivative of a periodic grid function on [0, L).
Field1D derivative(const Field1D& f, double L) {
  std::array<cd, kGrid> c{};
  for (int m = 0; m < kGrid; ++m) {
    for (int j = 0; j < kGrid; ++j) c[m] += f[j] * std::polar(1.0, -2 * kPi * m * j / kGrid);
    c[m] /= kGrid;
  }
  Field1D d{};
  for (int j = 0; j < kGrid; ++j) {
    cd s = 0;
    for (int m = 0; m < kGrid; ++m) {
      const int mm = m <= kGrid / 2 ? m : m - kGrid;
      if (2 * mm == kGrid) continue;
      s += cd(0, 2 * kPi * mm / L) * c[m] * std::polar(1.0, 2 * kPi * m * j / kGrid);
    }
    d[j] = s.real();
  }
  return d;
}

struct State {
  Field1D n, T;
  std::array<Field1D, 3> w;  // x, y, z (w_z = 0 in d = 2)
};

// d/dt of (n, T, w) for U = a y x_hat + w(xi), xi = khat . r, khat = (0, khat_y, khat_z), in d
// dimensions (indices 0..d-1; d = 2 has no z):
//   d_t n = -d_i (n w_i)
//   d_t w_j = -a w_y delta_jx - w_i d_i w_j - (1/n) d_i P_ij
//   d_t T = -w_i d_i T - (2/(d n)) (P_ij d_i U_j + d_i q_i) - zeta0 T - zeta_U T d_i w_i
//   P_ij = p delta_ij - eta (d_i U_j + d_j U_i - (2/d) delta_ij div U) - gamma delta_ij div U
//   q_i = -mu d_i n - kappa d_i T,  d_i U_j = a delta_iy delta_jx + khat_i w_j'
// with every coefficient at the local (n, T) and d_i f = khat_i f'(xi).
State rhs(const State& s, double a, double alpha, int d, const std::array<double, 3>& khat,
          double L) {
  State r{};
  Field1D eta{}, gamma{}, p{}, kappa{}, mu{}, zeta0{}, zetaU{};
  for (int j = 0; j < kGrid; ++j) {
    const th::Coefficients c = th::enskog_coefficients(s.n[j], s.T[j], alpha, d);
    eta[j] = c.eta;
    gamma[j] = c.gamma;
    p[j] = c.p;
    kappa[j] = c.kappa;
    mu[j] = c.mu;
    zeta0[j] = c.zeta0;
    zetaU[j] = c.zeta_U;
  }
  const Field1D dn = derivative(s.n, L), dT = derivative(s.T, L);
  std::array<Field1D, 3> dw{};
  for (int i = 0; i < d; ++i) dw[i] = derivative(s.w[i], L);
  // Grid-point tensors.
  std::array<std::array<Field1D, 3>, 3> P{};
  Field1D work{}, nflux{}, qxi{};
  for (int g = 0; g < kGrid; ++g) {
    double gradU[3][3] = {};
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) gradU[i][j] = khat[i] * dw[j][g];
    gradU[1][0] += a;
    double divU = 0;
    for (int i = 0; i < d; ++i) divU += gradU[i][i];
    double pw = 0;
    for (int i = 0; i < d; ++i) {
      for (int j = 0; j < d; ++j) {
        const double strain = gradU[i][j] + gradU[j][i] - (i == j ? 2.0 / d * divU : 0.0);
        P[i][j][g] = (i == j ? p[g] - gamma[g] * divU : 0.0) - eta[g] * strain;
        pw += P[i][j][g] * gradU[i][j];
      }
    }
    work[g] = pw;
    double wk = 0;
    for (int i = 0; i < d; ++i) wk += s.w[i][g] * khat[i];
    nflux[g] = s.n[g] * wk;
    qxi[g] = -mu[g] * dn[g] - kappa[g] * dT[g];  // q . khat
  }
  const Field1D dnflux = derivative(nflux, L), dq = derivative(qxi, L);
  // (div P)_j = khat_i (P_ij)'
  std::array<Field1D, 3> divP{};
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) {
      const Field1D dP = derivative(P[i][j], L);
      for (int g = 0; g < kGrid; ++g) divP[j][g] += khat[i] * dP[g];
    }
  }
  for (int g = 0; g < kGrid; ++g) {
    double wk = 0, divw = 0;
    for (int i = 0; i < d; ++i) {
      wk += s.w[i][g] * khat[i];
      divw += khat[i] * dw[i][g];
    }
    r.n[g] = -dnflux[g];
    for (int j = 0; j < d; ++j) {
      r.w[j][g] = -wk * dw[j][g] - divP[j][g] / s.n[g];
      if (j == 0) r.w[j][g] -= a * s.w[1][g];
    }
    r.T[g] = -wk * dT[g] - 2.0 / (d * s.n[g]) * (work[g] + dq[g]) - zeta0[g] * s.T[g] -
             zetaU[g] * s.T[g] * divw;
  }
  return r;
}

cd mode1(const Field1D& f) {
  cd c = 0;
  for (int j = 0; j < kGrid; ++j) c += f[j] * std::polar(1.0, -2 * kPi * j / kGrid);
  return c / double(kGrid);
}

// Largest distance from an element of a to the nearest element of b (and back): the two spectra
// as sets, without relying on an ordering of nearly equal values.
double set_distance(const std::vector<cd>& a, const std::vector<cd>& b) {
  auto one_way = [](const std::vector<cd>& p, const std::vector<cd>& q) {
    double worst = 0;
    for (cd x : p) {
      double best = 1e300;
      for (cd y : q) best = std::min(best, std::abs(x - y));
      worst = std::max(worst, best);
    }
    return worst;
  };
  return std::max(one_way(a, b), one_way(b, a));
}

std::vector<cd> sorted_eigenvalues(const th::Matrix5c& m, int size) {
  const Eigen::MatrixXcd block = m.topLeftCorner(size, size);
  const Eigen::VectorXcd lam = block.eigenvalues();
  std::vector<cd> out(lam.data(), lam.data() + lam.size());
  std::sort(out.begin(), out.end(), [](cd p, cd q) {
    return p.real() != q.real() ? p.real() < q.real() : p.imag() < q.imag();
  });
  return out;
}

}  // namespace

// theta = 0 is the k-along-z operator of today, entry by entry and bit for bit.
TEST(TheoryDirections, ThetaZeroIsTheOperatorAlongZExactly) {
  for (double n : {0.1, 0.25, 0.5}) {
    for (double alpha : {0.6, 0.9, 1.0}) {
      const th::LinearizedHydrodynamics op(n, 1.3, alpha);
      for (double k : {0.0, 0.1662, 0.7}) {
        const auto [ky, kz] = op.components(k, 0.0);
        EXPECT_EQ(ky, 0.0);
        EXPECT_EQ(kz, k);
        const th::Matrix5c a = op.matrix(ky, kz), b = op.matrix(k);
        for (int i = 0; i < 5; ++i)
          for (int j = 0; j < 5; ++j) EXPECT_EQ(a(i, j), b(i, j)) << i << "," << j;
        // The real form restricted to (dn, dT, i du_z) is the longitudinal block (to the last bits:
        // D (k k) against (D k) k).
        const Eigen::MatrixXd r = op.real_operator(ky, kz);
        const Eigen::Matrix3d l = op.longitudinal_block(k);
        const int idx[3] = {0, 1, 4};
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(r(idx[i], idx[j]), l(i, j));
        EXPECT_EQ(th::critical_wavevector_closed_form(op, 0.0),
                  th::critical_wavevector_closed_form(op));
        EXPECT_EQ(th::growth_rate(op, k, 0.0), th::spectrum(op, k).growth_rate());
      }
    }
  }
}

// The real operator is the complex one in the variables (dn, dT, i du): C^-1 M C = R with
// C = diag(1, 1, -i, -i, -i). Exact up to rounding of the products by +-i (none: 1e-15).
TEST(TheoryDirections, RealFormIsTheComplexOperator) {
  for (int d : {2, 3}) {
    const th::LinearizedHydrodynamics op = th::LinearizedHydrodynamics::steady(0.25, 1.0, 0.7, d);
    const th::Matrix5c m = op.matrix(0.13, 0.21);
    const Eigen::MatrixXd r = op.real_operator(0.13, 0.21);
    const cd c[5] = {1.0, 1.0, cd(0, -1), cd(0, -1), cd(0, -1)};
    for (int i = 0; i < d + 2; ++i) {
      for (int j = 0; j < d + 2; ++j) {
        EXPECT_NEAR(std::abs(m(i, j) * c[j] / c[i] - r(i, j)), 0.0, 1e-15) << d << ":" << i << j;
      }
    }
  }
}

// For v = random complex (dn, dT, du), base + eps Re(v e^{i k . r}) has, to first order, a mode-1
// right-hand side (M v)/2. Same tolerance as theory_linearisation_test (1e-7 relative to |M v|):
// central difference truncation ~eps^2, rounding ~1e-16 / eps.
TEST(TheoryDirections, OperatorMatchesNonlinearBalanceEquations) {
  const std::array<cd, 5> v = {cd(0.3, -0.2), cd(-0.5, 0.4), cd(0.7, 0.1), cd(-0.2, 0.6),
                               cd(0.4, -0.3)};
  for (int d : {3, 2}) {
    for (double n0 : {0.1, 0.3}) {
      for (double alpha : {0.6, 0.9}) {
        for (double theta : {0.0, 0.4, 1.1, kPi / 2}) {
          if (d == 2 && theta != kPi / 2) continue;
          for (double k : {0.17, 0.9}) {
            SCOPED_TRACE("d = " + std::to_string(d) + " n = " + std::to_string(n0) +
                         " alpha = " + std::to_string(alpha) + " theta = " + std::to_string(theta) +
                         " k = " + std::to_string(k));
            const double T0 = 1.7;
            const th::LinearizedHydrodynamics op =
                th::LinearizedHydrodynamics::steady(n0, T0, alpha, d);
            const double a = op.shear_rate();
            const auto [ky, kz] = op.components(k, theta);
            const std::array<double, 3> khat = {0.0, ky / k, kz / k};
            const double L = 2 * kPi / k;
            const double u = std::sqrt(T0);
            const double scale[5] = {n0, T0, u, u, d == 3 ? u : 0.0};
            auto state = [&](double eps) {
              State s{};
              for (int j = 0; j < kGrid; ++j) {
                const cd e = std::polar(1.0, 2 * kPi * j / kGrid);
                auto pert = [&](int f) { return eps * scale[f] * (v[f] * e).real(); };
                s.n[j] = n0 + pert(0);
                s.T[j] = T0 + pert(1);
                for (int i = 0; i < 3; ++i) s.w[i][j] = pert(2 + i);
              }
              return s;
            };
            const double eps = 1e-6;
            const State rp = rhs(state(eps), a, alpha, d, khat, L);
            const State rm = rhs(state(-eps), a, alpha, d, khat, L);
            auto lin = [&](const Field1D& p, const Field1D& m) {
              Field1D dd{};
              for (int j = 0; j < kGrid; ++j) dd[j] = (p[j] - m[j]) / (2 * eps);
              return 2.0 * mode1(dd);
            };
            const std::array<cd, 5> numeric = {lin(rp.n, rm.n), lin(rp.T, rm.T),
                                               lin(rp.w[0], rm.w[0]), lin(rp.w[1], rm.w[1]),
                                               lin(rp.w[2], rm.w[2])};
            th::Vector5c x;
            for (int f = 0; f < 5; ++f) x(f) = scale[f] * v[f];
            const th::Vector5c mx = op.matrix(ky, kz) * x;
            double diff = 0;
            for (int f = 0; f < 5; ++f) diff += std::norm(numeric[f] - mx(f));
            EXPECT_LT(std::sqrt(diff), 1e-7 * mx.norm());
          }
        }
      }
    }
  }
}

// Without shear (a = 0) the base state is isotropic: the spectrum does not depend on the direction.
// Eigenvalues of the same 5x5 problem in rotated coordinates: equal to 1e-7 (the transverse roots
// -nu k^2 are degenerate, and a general eigensolver splits defective or degenerate roots by up to
// ~sqrt(eps) |M| ~ 1e-8).
TEST(TheoryDirections, WithoutShearTheSpectrumIsIsotropic) {
  for (double alpha : {1.0, 0.7}) {
    const th::LinearizedHydrodynamics op(0.25, 1.0, alpha, 0.0);
    for (double k : {0.2, 0.8}) {
      const std::vector<cd> ref = sorted_eigenvalues(op.matrix(0.0, k), 5);
      for (double theta : {0.3, 0.9, kPi / 2}) {
        const std::vector<cd> got =
            sorted_eigenvalues(op.matrix(k * std::sin(theta), k * std::cos(theta)), 5);
        EXPECT_LT(set_distance(got, ref), 1e-7) << theta;
      }
      EXPECT_NEAR(th::growth_rate(op, k, 1.0), th::growth_rate(op, k, 0.0), 1e-10);
    }
    // ... and k_c does not either: the extra term of the discriminant is proportional to a^2.
    EXPECT_EQ(th::instability_discriminant(op, 0.1, 1.2), th::instability_discriminant(op, 0.1));
  }
}

// k -> -k (complex conjugate operator) and k_y -> -k_y (the reflection y -> -y, x -> -x that maps
// the shear flow onto itself) leave the growth rate unchanged; the spectrum at (k_y, k_z) is the
// conjugate of that at (-k_y, -k_z). 1e-12 relative.
TEST(TheoryDirections, SpectrumSymmetries) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  for (double theta : {0.2, 0.7, 1.3}) {
    const double k = 0.3, ky = k * std::sin(theta), kz = k * std::cos(theta);
    const std::vector<cd> a = sorted_eigenvalues(op.matrix(ky, kz), 5);
    const std::vector<cd> b = sorted_eigenvalues(op.matrix(-ky, -kz).conjugate(), 5);
    std::vector<cd> c = sorted_eigenvalues(op.matrix(-ky, kz), 5);
    EXPECT_LT(set_distance(a, b), 1e-12);
    std::vector<cd> ac = c;
    for (cd& x : ac) x = std::conj(x);
    c.insert(c.end(), ac.begin(), ac.end());
    EXPECT_LT(set_distance(a, c), 1e-12);  // as sets of real parts, up to conjugation
    EXPECT_NEAR(th::growth_rate(op, k, theta), a.back().real(), 1e-12);
  }
}

// The discriminant is the determinant of the real operator at lambda = 0 (the product of the
// roots) divided by nu^2 k^6 (d = 3: the (n, T, u_L, u_x) block gives -nu k^4, the in-plane
// transverse root -nu k^2) or by -nu k^4 (d = 2). Against Eigen's determinant, 1e-9 relative.
TEST(TheoryDirections, DiscriminantIsTheDeterminant) {
  for (int d : {2, 3}) {
    const th::LinearizedHydrodynamics op = th::LinearizedHydrodynamics::steady(0.2, 1.0, 0.7, d);
    const double nu = op.kinematic_viscosity();
    for (double theta : {0.0, 0.5, kPi / 2}) {
      for (double k : {0.05, 0.3}) {
        const auto [ky, kz] = op.components(k, theta);
        const double det = op.real_operator(ky, kz).determinant();
        const double k4 = k * k * k * k;
        const double factor = d == 3 ? nu * nu * k4 * k * k : -nu * k4;
        EXPECT_NEAR(det, factor * th::instability_discriminant(op, k, theta), 1e-9 * std::abs(det))
            << d << " " << theta << " " << k;
      }
    }
  }
}

// d = 2 coefficients: Henderson's contact value, the disk equation of state p* = 1 + (1 + alpha)
// phi chi, the elastic Enskog values for disks (Gass 1971: eta* = 1/chi + 2 phi + (1 + 8/pi)
// phi^2 chi, kappa* = 1/chi + 3 phi + (9/4 + 4/pi) phi^2 chi, gamma* = (16/pi) phi^2 chi), the
// reference scales, the cooling-rate identity n d zeta0/dn = zeta0 (1 + phi d ln chi/d phi), and
// the automatic derivatives against centred differences (1e-6 relative). Rounding: 1e-12.
TEST(TheoryDirections, TwoDimensionalCoefficients) {
  for (double n : {0.05, 0.3, 0.7}) {
    const double phi = kPi * n / 4;
    const th::ReducedCoefficients e = th::reduced_coefficients(n, 1.0, 2);
    const double chi = (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi));
    EXPECT_NEAR(e.phi, phi, 1e-15);
    EXPECT_NEAR(e.chi, chi, 1e-12 * chi);
    EXPECT_NEAR(e.pstar, 1 + 2 * phi * chi, 1e-12);
    EXPECT_NEAR(e.eta_star, 1 / chi + 2 * phi + (1 + 8 / kPi) * phi * phi * chi, 1e-12);
    EXPECT_NEAR(e.kappa_star, 1 / chi + 3 * phi + (9.0 / 4 + 4 / kPi) * phi * phi * chi, 1e-12);
    EXPECT_NEAR(e.gamma_star, 16 / kPi * phi * phi * chi, 1e-12);
    EXPECT_EQ(e.zeta_star, 0.0);
    EXPECT_EQ(e.cstar, 0.0);
    for (double alpha : {0.6, 0.9}) {
      const th::ReducedCoefficients r = th::reduced_coefficients(n, alpha, 2);
      EXPECT_NEAR(r.pstar, 1 + (1 + alpha) * phi * chi, 1e-12);
      const th::CoefficientsWithDerivatives c =
          th::enskog_coefficients_with_derivatives(n, 1.3, alpha, 2);
      EXPECT_NEAR(n * c.d_density.zeta0, c.value.zeta0 * (1 + phi * r.dchi_dphi / r.chi),
                  1e-12 * c.value.zeta0);
      const double h = 1e-5 * n;
      const th::Coefficients up = th::enskog_coefficients(n + h, 1.3, alpha, 2);
      const th::Coefficients dn = th::enskog_coefficients(n - h, 1.3, alpha, 2);
      EXPECT_NEAR(c.d_density.eta, (up.eta - dn.eta) / (2 * h), 1e-6 * std::abs(c.d_density.eta));
      EXPECT_NEAR(c.d_density.mu, (up.mu - dn.mu) / (2 * h), 1e-6 * std::abs(c.d_density.mu));
      EXPECT_NEAR(c.d_density.p, (up.p - dn.p) / (2 * h), 1e-6 * std::abs(c.d_density.p));
    }
  }
  EXPECT_NEAR(th::eta0(1.0, 2), 0.5 / std::sqrt(kPi), 1e-15);
  EXPECT_NEAR(th::kappa0(1.0, 2), 2 / std::sqrt(kPi), 1e-15);
  EXPECT_THROW(th::enskog_coefficients(0.3, 1.0, 0.7, 4), std::invalid_argument);
  EXPECT_THROW(th::enskog_coefficients(1.3, 1.0, 0.7, 2), std::invalid_argument);  // phi > 1
  EXPECT_THROW(th::LinearizedHydrodynamics::steady(0.3, 1.0, 0.7, 1), std::invalid_argument);
}

// Closed-form k_c(theta) against the eigenvalue crossing of the full operator, 1e-8 relative; the
// study's state is most unstable along z and stable along y.
TEST(TheoryDirections, CriticalWavevectorPerDirection) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  const std::vector<th::DirectionPoint> dirs = th::critical_wavevector_vs_direction(op, 13);
  ASSERT_EQ(dirs.size(), 13u);
  EXPECT_EQ(dirs.front().theta, 0.0);
  EXPECT_EQ(dirs.back().theta, kPi / 2);
  for (const th::DirectionPoint& p : dirs) {
    if (p.k_c > 0.0) {
      EXPECT_NEAR(p.k_c_crossing, p.k_c, 1e-8 * p.k_c) << p.theta;
    } else {
      EXPECT_EQ(p.k_c_crossing, 0.0) << p.theta;
    }
  }
  for (std::size_t i = 1; i < dirs.size(); ++i) EXPECT_LE(dirs[i].k_c, dirs[i - 1].k_c);
  EXPECT_NEAR(dirs.front().k_c, 0.237814, 1e-6);
  EXPECT_EQ(dirs.back().k_c, 0.0);
  // Growth at a wavevector below k_c(theta) and decay above, per direction.
  for (const th::DirectionPoint& p : dirs) {
    if (p.k_c > 0.0) {
      EXPECT_GT(th::growth_rate(op, 0.9 * p.k_c, p.theta), 0.0) << p.theta;
      EXPECT_LT(th::growth_rate(op, 1.1 * p.k_c, p.theta), 0.0) << p.theta;
    }
  }
  EXPECT_THROW(th::critical_wavevector_closed_form(op, -0.1), std::invalid_argument);
  EXPECT_THROW(th::critical_wavevector_closed_form(op, 2.0), std::invalid_argument);
}

// Box modes of the study's large cube (N = 13500, L = 37.8): (m, l) = (0, 1), k along z, grows
// (+0.028962, docs/theory.md section 7); it is also the first to turn unstable as L grows.
TEST(TheoryDirections, BoxModes) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  const double L = th::box_length(0.25, 13500);
  const std::vector<th::BoxMode> modes = th::box_modes(op, L, 3);
  ASSERT_EQ(modes.size(), 15u);
  EXPECT_EQ(modes.front().m, 0);
  EXPECT_EQ(modes.front().l, 1);
  EXPECT_NEAR(modes.front().growth_rate, 0.028962, 1e-6);
  for (std::size_t i = 1; i < modes.size(); ++i)
    EXPECT_LE(modes[i].growth_rate, modes[i - 1].growth_rate);
  const th::BoxMode first = th::first_unstable_box_mode(modes);
  EXPECT_EQ(first.m, 0);
  EXPECT_EQ(first.l, 1);
  EXPECT_NEAR(first.L_c, 2 * kPi / 0.237814, 1e-3);
  // d = 2: only (m, 0), k along y.
  const th::LinearizedHydrodynamics op2 = th::LinearizedHydrodynamics::steady(0.05, 1.0, 0.7, 2);
  const std::vector<th::BoxMode> m2 = th::box_modes(op2, 100.0, 3);
  ASSERT_EQ(m2.size(), 3u);
  for (const th::BoxMode& b : m2) {
    EXPECT_EQ(b.l, 0);
    EXPECT_EQ(b.theta, kPi / 2);
  }
}

// d = 2: the energy balance eta a^2 = n zeta0 T, box L = sqrt(N / n), N_c = n (2 pi / k_c)^2,
// the k-along-y operator is the matrix(k) of a 2-D operator, spectrum()/longitudinal_block are
// refused.
TEST(TheoryDirections, TwoDimensions) {
  const double n = 0.1, alpha = 0.7;
  const th::Coefficients c = th::enskog_coefficients(n, 1.0, alpha, 2);
  const double a = th::energy_balance_shear_rate(n, 1.0, alpha, 2);
  EXPECT_NEAR(c.eta * a * a, n * c.zeta0, 1e-14);
  EXPECT_NEAR(th::energy_balance_temperature(n, 2 * a, alpha, 2), 4.0, 1e-12);
  EXPECT_NEAR(th::box_length(n, 1000, 2), 100.0, 1e-12);
  EXPECT_NEAR(th::critical_particle_number(n, 2 * kPi / 10.0, 2), 10.0, 1e-12);
  const th::LinearizedHydrodynamics op = th::LinearizedHydrodynamics::steady(n, 1.0, alpha, 2);
  EXPECT_EQ(op.dimension(), 2);
  EXPECT_EQ(op.shear_rate(), a);
  const th::Matrix5c m = op.matrix(0.3), my = op.matrix(0.3, 0.0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(m(4, i), cd(0.0));
    EXPECT_EQ(m(i, 4), cd(0.0));
    for (int j = 0; j < 5; ++j) EXPECT_EQ(m(i, j), my(i, j));
  }
  EXPECT_EQ(th::directional_eigenvalues(op, 0.3, 0.0).size(), 4u);
  EXPECT_THROW(th::spectrum(op, 0.3), std::invalid_argument);
  // k -> 0: four conserved/slow roots at 0 and the temperature relaxation -zeta0.
  const std::vector<cd> lam = th::directional_eigenvalues(op, 1e-7, 0.0);
  EXPECT_NEAR(lam.back().real(), -c.zeta0, 1e-6);
  const th::StabilitySummary s = th::stability_summary(n, alpha, 1000, 1.0, 2);
  EXPECT_EQ(s.dimension, 2);
  EXPECT_NEAR(s.box_length, 100.0, 1e-12);
  if (s.k_c > 0.0 && std::isfinite(s.k_c)) {
    EXPECT_NEAR(s.k_c_crossing, s.k_c, 1e-8 * s.k_c);
    EXPECT_EQ(s.unstable, s.k_box < s.k_c);
  }
}
