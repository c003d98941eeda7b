// The linear operator M(k) of uniform shear and its spectrum (theory/linear_operator.hpp,
// theory/spectrum.hpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "theory/linear_operator.hpp"
#include "theory/spectrum.hpp"

namespace th = granshear::theory;
using th::Branch;
using th::Field;

// At k = 0 the fields are uniform: mass and momentum are conserved, so n, u_x, u_y, u_z give four
// zero eigenvalues. T is not conserved: a homogeneous dT obeys d_t T = 2 eta a^2/(3n) - zeta0 T
// linearised at fixed n and a, with eta ~ T^(1/2) and zeta0 T ~ T^(3/2):
//   d_t dT = [(1/2) 2 eta a^2/(3 n T) - (3/2) zeta0] dT = [zeta0/2 - 3 zeta0/2] dT = -zeta0 dT
// using the energy balance 2 eta a^2/(3n) = zeta0 T. So the fifth eigenvalue is -zeta0.
// Tolerance 1e-12 zeta0 (rounding; the k = 0 blocks are triangular).
TEST(TheoryLinearOperator, ZeroWavevector) {
  for (double n : {0.05, 0.25, 0.5}) {
    for (double alpha : {0.6, 0.7, 0.9}) {
      for (double T : {1.0, 2.5}) {
        const th::LinearizedHydrodynamics op(n, T, alpha);
        const double zeta0 = op.coefficients().value.zeta0;
        const th::Spectrum s = th::spectrum(op, 0.0);
        int zeros = 0;
        int cooling = 0;
        for (const th::Mode& m : s.modes) {
          if (std::abs(m.eigenvalue) < 1e-12 * zeta0) ++zeros;
          if (std::abs(m.eigenvalue + zeta0) < 1e-12 * zeta0) ++cooling;
        }
        EXPECT_EQ(zeros, 4);
        EXPECT_EQ(cooling, 1);
        EXPECT_NEAR(op.A_T(0.0), -zeta0, 1e-12 * zeta0);
        // The same from a general-purpose complex eigensolver on the full 5x5 matrix. The shear
        // block is defective (Jordan, a != 0), which perturbs its double root by up to
        // sqrt(eps |a|) ~ 1e-8: hence 1e-7 here.
        const Eigen::ComplexEigenSolver<th::Matrix5c> es(op.matrix(0.0));
        int z2 = 0, c2 = 0;
        for (int i = 0; i < 5; ++i) {
          if (std::abs(es.eigenvalues()(i)) < 1e-7) ++z2;
          if (std::abs(es.eigenvalues()(i) + zeta0) < 1e-7) ++c2;
        }
        EXPECT_EQ(z2, 4);
        EXPECT_EQ(c2, 1);
      }
    }
  }
}

// The energy balance makes the base state steady.
TEST(TheoryLinearOperator, BaseStateIsSteady) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  EXPECT_NEAR(op.heating_imbalance(), 0.0, 1e-14);
  const th::LinearizedHydrodynamics off(0.25, 1.0, 0.7, 1.0);
  EXPECT_GT(off.heating_imbalance(), 0.0);
}

// The shear modes u_x, u_y decay with nu k^2, nu = eta/n, whatever the longitudinal block does; in
// M, u_y feeds u_x through -a. Exact entries (tolerance: rounding, 1e-14 relative).
TEST(TheoryLinearOperator, ShearModesDecayWithKinematicViscosity) {
  for (double alpha : {0.6, 0.7, 0.9, 1.0}) {
    const th::LinearizedHydrodynamics op(0.25, 1.0, alpha);
    const double nu = op.coefficients().value.eta / 0.25;
    EXPECT_NEAR(op.kinematic_viscosity(), nu, 1e-15);
    for (double k : {0.05, 0.1662, 0.5, 2.0}) {
      const th::Spectrum s = th::spectrum(op, k);
      EXPECT_NEAR(s[Branch::shear_x].eigenvalue.real(), -nu * k * k, 1e-14 * nu * k * k);
      EXPECT_NEAR(s[Branch::shear_y].eigenvalue.real(), -nu * k * k, 1e-14 * nu * k * k);
      EXPECT_EQ(s[Branch::shear_x].eigenvalue.imag(), 0.0);
      const th::Matrix5c m = op.matrix(k);
      EXPECT_EQ(m(th::index(Field::ux), th::index(Field::uy)), th::Complex(-op.shear_rate()));
      // No coupling between the shear block and the longitudinal block.
      for (int i : {0, 1, 4}) {
        for (int j : {2, 3}) {
          EXPECT_EQ(m(i, j), th::Complex(0.0));
          EXPECT_EQ(m(j, i), th::Complex(0.0));
        }
      }
    }
  }
}

// Every eigenvector satisfies ||M v - lambda v|| < 1e-10 ||v|| (Euclidean norms of the physical
// vectors). The shear_y vector is, for a != 0, a generalised eigenvector: it is checked against its
// Jordan chain relation (M - lambda) w = -a v_x with the same tolerance. The longitudinal vectors
// come from a backward-stable real eigensolver: residuals are ~eps ||M|| ~ 1e-15, far inside 1e-10,
// even near the exceptional points where two roots merge (there the eigenvectors are
// ill-conditioned but still have small residuals).
TEST(TheoryLinearOperator, EigenvectorResiduals) {
  for (double n : {0.05, 0.25, 0.5}) {
    for (double alpha : {0.3, 0.6, 0.7, 0.9, 1.0}) {
      const th::LinearizedHydrodynamics op(n, 1.0, alpha);
      for (int i = 0; i <= 300; ++i) {
        const double k = 3.0 * i / 300.0;
        const th::Matrix5c m = op.matrix(k);
        const th::Spectrum s = th::spectrum(op, k);
        for (const th::Mode& mode : s.modes) {
          SCOPED_TRACE(std::string(th::branch_name(mode.branch)) + " k = " + std::to_string(k) +
                       " n = " + std::to_string(n) + " alpha = " + std::to_string(alpha));
          const th::Vector5c v = mode.vector;
          th::Vector5c r = m * v - mode.eigenvalue * v;
          if (mode.generalized) r -= mode.chain * s[Branch::shear_x].vector;
          EXPECT_LT(r.norm(), 1e-10 * v.norm());
          EXPECT_GT(v.norm(), 0.0);
        }
        EXPECT_EQ(s[Branch::shear_y].generalized, alpha < 1.0);
      }
    }
  }
}

// Hard spheres have no energy scale: at fixed k every eigenvalue scales as sqrt(T) (a ~ sqrt(T) at
// the energy balance). Rounding only: 1e-12 relative to the largest eigenvalue.
TEST(TheoryLinearOperator, EigenvaluesScaleWithSqrtTemperature) {
  const th::LinearizedHydrodynamics op1(0.25, 1.0, 0.7);
  const th::LinearizedHydrodynamics op4(0.25, 4.0, 0.7);
  EXPECT_NEAR(op4.shear_rate(), 2.0 * op1.shear_rate(), 1e-14);
  for (double k : {0.0, 0.1, 0.1662, 0.3, 1.0, 2.5}) {
    const th::Spectrum s1 = th::spectrum(op1, k);
    const th::Spectrum s4 = th::spectrum(op4, k);
    double scale = 0.0;
    for (const th::Mode& m : s1.modes) scale = std::max(scale, std::abs(m.eigenvalue));
    for (th::Branch b : th::kAllBranches) {
      EXPECT_LT(std::abs(s4[b].eigenvalue - 2.0 * s1[b].eigenvalue), 1e-12 * scale)
          << th::branch_name(b) << " k = " << k;
    }
  }
}

// Elastic fluid at rest (alpha = 1, a = 0): ordinary Navier-Stokes-Fourier hydrodynamics. At small
// k the sound pair has frequency c k with the adiabatic sound speed
//   c^2 = (dp/dn)_T + T (dp/dT)_n^2 / (n^2 c_v),  c_v = 3/2,
// and the heat mode decays as -kappa k^2 / (n c_p), c_p = c_v c^2 / (dp/dn)_T.
// At k = 1e-3 the next corrections are O(k^2) relative ~ 1e-6 (sound) and O(k^2) (heat); tolerance
// 1e-5 relative.
TEST(TheoryLinearOperator, ElasticFluidHasNavierStokesSoundAndHeat) {
  for (double n : {0.1, 0.25, 0.5}) {
    const double T = 1.0;
    const th::LinearizedHydrodynamics op(n, T, 1.0);
    EXPECT_EQ(op.shear_rate(), 0.0);
    const th::CoefficientsWithDerivatives& c = op.coefficients();
    const double pn = c.d_density.p, pT = c.d_temperature.p;
    const double c2 = pn + T * pT * pT / (n * n * 1.5);
    const double k = 1e-3;
    const th::Spectrum s = th::spectrum(op, k);
    EXPECT_NEAR(s[Branch::sound_plus].eigenvalue.imag(), std::sqrt(c2) * k,
                1e-5 * std::sqrt(c2) * k);
    EXPECT_NEAR(s[Branch::sound_minus].eigenvalue.imag(), -std::sqrt(c2) * k,
                1e-5 * std::sqrt(c2) * k);
    const double cp = 1.5 * c2 / pn;
    const double heat = -c.value.kappa * k * k / (n * cp);
    EXPECT_NEAR(s[Branch::heat].eigenvalue.real(), heat, 1e-5 * std::abs(heat));
    EXPECT_EQ(s[Branch::heat].eigenvalue.imag(), 0.0);
  }
}

// Branch labels follow their definition: heat is the real longitudinal root with the largest real
// part; a complex pair is sound+ (Im > 0) and sound- (Im < 0).
TEST(TheoryLinearOperator, BranchLabels) {
  const th::LinearizedHydrodynamics op(0.25, 1.0, 0.7);
  for (int i = 0; i <= 200; ++i) {
    const double k = 4.0 * i / 200.0;
    const th::Spectrum s = th::spectrum(op, k);
    const auto& h = s[Branch::heat].eigenvalue;
    const auto& sp = s[Branch::sound_plus].eigenvalue;
    const auto& sm = s[Branch::sound_minus].eigenvalue;
    EXPECT_EQ(h.imag(), 0.0);
    EXPECT_GE(h.real(), sp.real());
    EXPECT_GE(h.real(), sm.real());
    if (sp.imag() != 0.0) {
      EXPECT_GT(sp.imag(), 0.0);
      EXPECT_EQ(sm, std::conj(sp));
    } else {
      EXPECT_GE(sp.real(), sm.real());
    }
  }
}
