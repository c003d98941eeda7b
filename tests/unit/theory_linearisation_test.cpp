// An independent check of the linear operator M(k): the nonlinear balance equations with the
// constitutive relations of docs/theory.md section 3, written out here for fields that depend on z
// only, evaluated on a periodic grid around a single Fourier mode and differentiated numerically in
// the perturbation amplitude. This verifies every sign, factor and coefficient derivative in M
// without using the hand linearisation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"

namespace th = granshear::theory;
using cd = std::complex<double>;

namespace {

constexpr int kGrid = 16;
using Field1D = std::array<double, kGrid>;

// Spectral derivative of a periodic grid function on [0, L).
Field1D derivative(const Field1D& f, double L) {
  std::array<cd, kGrid> c{};
  for (int m = 0; m < kGrid; ++m) {
    for (int j = 0; j < kGrid; ++j) {
      c[m] += f[j] * std::polar(1.0, -2 * std::numbers::pi * m * j / kGrid);
    }
    c[m] /= kGrid;
  }
  Field1D d{};
  for (int j = 0; j < kGrid; ++j) {
    cd s = 0;
    for (int m = 0; m < kGrid; ++m) {
      const int mm = m <= kGrid / 2 ? m : m - kGrid;
      if (2 * mm == kGrid) continue;  // drop the Nyquist mode
      const double km = 2 * std::numbers::pi * mm / L;
      s += cd(0, km) * c[m] * std::polar(1.0, 2 * std::numbers::pi * m * j / kGrid);
    }
    d[j] = s.real();
  }
  return d;
}

struct State {
  Field1D n, T, wx, wy, wz;
};

// d/dt of (n, T, w_x, w_y, w_z), the flow being U = (a y + w_x(z), w_y(z), w_z(z)):
//   d_t n   = -d_z(n w_z)
//   d_t w_x = -a w_y - w_z d_z w_x - (1/n) d_z P_zx,   P_zx = -eta d_z w_x
//   d_t w_y = -w_z d_z w_y - (1/n) d_z P_zy,           P_zy = -eta d_z w_y
//   d_t w_z = -w_z d_z w_z - (1/n) d_z P_zz,           P_zz = p - (4 eta/3 + gamma) d_z w_z
//   d_t T   = -w_z d_z T - (2/(3n)) (P_ij d_i U_j + d_z q_z) - zeta0 T - zeta_U T d_z w_z
//   P_ij d_i U_j = P_yx a + P_zx d_z w_x + P_zy d_z w_y + P_zz d_z w_z,  P_yx = -eta a,
//   q_z = -mu d_z n - kappa d_z T,
// with every coefficient evaluated at the local (n(z), T(z)).
State rhs(const State& s, double a, double alpha, double L) {
  State r{};
  Field1D eta{}, gamma{}, p{}, kappa{}, mu{}, zeta0{}, zetaU{};
  for (int j = 0; j < kGrid; ++j) {
    const th::Coefficients c = th::enskog_coefficients(s.n[j], s.T[j], alpha);
    eta[j] = c.eta;
    gamma[j] = c.gamma;
    p[j] = c.p;
    kappa[j] = c.kappa;
    mu[j] = c.mu;
    zeta0[j] = c.zeta0;
    zetaU[j] = c.zeta_U;
  }
  const Field1D dn = derivative(s.n, L), dT = derivative(s.T, L);
  const Field1D dwx = derivative(s.wx, L), dwy = derivative(s.wy, L), dwz = derivative(s.wz, L);
  Field1D flux{}, Pzx{}, Pzy{}, Pzz{}, qz{};
  for (int j = 0; j < kGrid; ++j) {
    flux[j] = s.n[j] * s.wz[j];
    Pzx[j] = -eta[j] * dwx[j];
    Pzy[j] = -eta[j] * dwy[j];
    Pzz[j] = p[j] - (4.0 / 3.0 * eta[j] + gamma[j]) * dwz[j];
    qz[j] = -mu[j] * dn[j] - kappa[j] * dT[j];
  }
  const Field1D dflux = derivative(flux, L), dPzx = derivative(Pzx, L), dPzy = derivative(Pzy, L),
                dPzz = derivative(Pzz, L), dqz = derivative(qz, L);
  for (int j = 0; j < kGrid; ++j) {
    const double n = s.n[j], T = s.T[j];
    r.n[j] = -dflux[j];
    r.wx[j] = -a * s.wy[j] - s.wz[j] * dwx[j] - dPzx[j] / n;
    r.wy[j] = -s.wz[j] * dwy[j] - dPzy[j] / n;
    r.wz[j] = -s.wz[j] * dwz[j] - dPzz[j] / n;
    const double work = -eta[j] * a * a + Pzx[j] * dwx[j] + Pzy[j] * dwy[j] + Pzz[j] * dwz[j];
    r.T[j] =
        -s.wz[j] * dT[j] - 2.0 / (3.0 * n) * (work + dqz[j]) - zeta0[j] * T - zetaU[j] * T * dwz[j];
  }
  return r;
}

// Mode-1 Fourier coefficient (1/N) sum_j f_j e^{-i k z_j}.
cd mode1(const Field1D& f) {
  cd c = 0;
  for (int j = 0; j < kGrid; ++j) c += f[j] * std::polar(1.0, -2 * std::numbers::pi * j / kGrid);
  return c / double(kGrid);
}

}  // namespace

// For v = random complex (dn, dT, du), the fields base + eps Re(v e^{ikz}) have, to first order,
// a mode-1 right-hand side (M v)/2. Central difference in eps (eps = 1e-6 in thermal units):
// truncation ~eps^2 ~ 1e-12, rounding ~1e-16 * (largest term ~ 1) / eps ~ 1e-10 relative to |M v|.
// Tolerance 1e-7 relative to |M v|.
TEST(TheoryLinearisation, OperatorMatchesNonlinearBalanceEquations) {
  const std::array<cd, 5> v = {cd(0.3, -0.2), cd(-0.5, 0.4), cd(0.7, 0.1), cd(-0.2, 0.6),
                               cd(0.4, -0.3)};
  for (double n0 : {0.1, 0.25, 0.5}) {
    for (double alpha : {0.6, 0.7, 0.9}) {
      for (double k : {0.1662, 0.5, 1.3}) {
        SCOPED_TRACE("n = " + std::to_string(n0) + " alpha = " + std::to_string(alpha) +
                     " k = " + std::to_string(k));
        const double T0 = 1.7;
        const th::LinearizedHydrodynamics op(n0, T0, alpha);
        const double a = op.shear_rate();
        const double L = 2 * std::numbers::pi / k;
        const double scale[5] = {n0, T0, std::sqrt(T0), std::sqrt(T0), std::sqrt(T0)};
        auto state = [&](double eps) {
          State s{};
          for (int j = 0; j < kGrid; ++j) {
            const cd e = std::polar(1.0, 2 * std::numbers::pi * j / kGrid);
            auto pert = [&](int f) { return eps * scale[f] * (v[f] * e).real(); };
            s.n[j] = n0 + pert(0);
            s.T[j] = T0 + pert(1);
            s.wx[j] = pert(2);
            s.wy[j] = pert(3);
            s.wz[j] = pert(4);
          }
          return s;
        };
        const double eps = 1e-6;
        const State rp = rhs(state(eps), a, alpha, L);
        const State rm = rhs(state(-eps), a, alpha, L);
        auto lin = [&](const Field1D& p, const Field1D& m) {
          Field1D d{};
          for (int j = 0; j < kGrid; ++j) d[j] = (p[j] - m[j]) / (2 * eps);
          return 2.0 * mode1(d);
        };
        const std::array<cd, 5> numeric = {lin(rp.n, rm.n), lin(rp.T, rm.T), lin(rp.wx, rm.wx),
                                           lin(rp.wy, rm.wy), lin(rp.wz, rm.wz)};
        th::Vector5c x;
        for (int f = 0; f < 5; ++f) x(f) = scale[f] * v[f];
        const th::Vector5c mx = op.matrix(k) * x;
        double diff = 0;
        for (int f = 0; f < 5; ++f) diff += std::norm(numeric[f] - mx(f));
        EXPECT_LT(std::sqrt(diff), 1e-7 * mx.norm());
        // The unperturbed state is steady (energy balance): the base right-hand side vanishes, up
        // to rounding: the spectral derivatives of constant fields are ~eps N k rather than 0, and
        // the heat-flux term differentiates twice and multiplies by mu/n (large in a dilute gas):
        // 1e-10 zeta0 T.
        const State r0 = rhs(state(0.0), a, alpha, L);
        const double cooling = op.coefficients().value.zeta0 * T0;
        for (int j = 0; j < kGrid; ++j) EXPECT_NEAR(r0.T[j], 0.0, 1e-10 * cooling);
      }
    }
  }
}
