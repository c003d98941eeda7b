// Enskog coefficients (docs/theory.md section 1): elastic and dilute limits, analytic derivatives.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "theory/enskog.hpp"

namespace th = granshear::theory;
using std::numbers::pi;

namespace {

const std::vector<double> kDensities = {0.01, 0.1, 0.25, 0.5, 0.8, 1.1};
const std::vector<double> kAlphas = {0.05, 0.3, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99, 1.0};

}  // namespace

// alpha = 1: no cooling, no Sonine correction, no density-gradient heat flux, and the viscosities
// and conductivity of the elastic Enskog fluid, written here in the textbook form with y = b n chi,
// b n = 4 phi (Chapman & Cowling, first Sonine approximation). Tolerance 1e-13 relative: the same
// quantity by a different arrangement of the arithmetic, so only rounding separates them.
TEST(TheoryEnskog, ElasticLimit) {
  for (double n : kDensities) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const th::ReducedCoefficients r = th::reduced_coefficients(n, 1.0);
    EXPECT_EQ(r.cstar, 0.0);
    EXPECT_EQ(r.zeta_star, 0.0);
    EXPECT_EQ(r.mu_star, 0.0);
    EXPECT_EQ(r.zeta_U, 0.0);
    const double phi = pi * n / 6.0;
    const double chi = r.chi;
    const double y = 4.0 * phi * chi;
    const double eta_enskog =
        (1.0 + 0.4 * y) * (1.0 + 0.4 * y) / chi + 48.0 / (25.0 * pi) * y * y / chi;
    const double kappa_enskog =
        ((1.0 + 0.6 * y) * (1.0 + 0.6 * y) + 32.0 / (25.0 * pi) * y * y) / chi;
    const double gamma_enskog = 16.0 / (5.0 * pi) * y * y / chi;
    EXPECT_NEAR(r.eta_star, eta_enskog, 1e-13 * eta_enskog);
    EXPECT_NEAR(r.kappa_star, kappa_enskog, 1e-13 * kappa_enskog);
    EXPECT_NEAR(r.gamma_star, gamma_enskog, 1e-13 * gamma_enskog);
    // The pressure is the Carnahan-Starling equation of state (1 + phi + phi^2 - phi^3)/(1 -
    // phi)^3.
    const double cs = (1.0 + phi + phi * phi - phi * phi * phi) / std::pow(1.0 - phi, 3);
    EXPECT_NEAR(r.pstar, cs, 1e-13 * cs);
    const th::Coefficients c = th::enskog_coefficients(n, 2.0, 1.0);
    EXPECT_EQ(c.zeta0, 0.0);
    EXPECT_EQ(c.mu, 0.0);
  }
}

// n -> 0: the collisional-transfer parts vanish and the dilute Brey-Dufty-Kim-Santos (1998)
// coefficients remain, here in BDKS's own form:
//   eta* = 1/(nu1 - zeta*/2), nu1 = (3 - alpha)(1 + alpha)/4 (1 - c*/64),
//   kappa* = (2/3)(1 + c*)/(nu2 - 2 zeta*), nu2 = (1 + alpha)/3 [1 + 33(1 - alpha)/16 + (19 - 3
//   alpha) c*/1024], mu* = 2 (zeta* kappa* + c*/3)/(2 nu2 - 3 zeta*), zeta* = (5/12)(1 - alpha^2)(1
//   + 3 c*/32), c* = 2 a2 = 32 (1 - alpha)(1 - 2 alpha^2)/(81 - 17 alpha + 30 alpha^2 (1 - alpha))
//   (van Noije & Ernst).
// At n = 1e-9 the collisional corrections are O(phi) ~ 5e-10, so the tolerance is 1e-8 relative.
TEST(TheoryEnskog, DiluteLimitIsBreyDuftyKimSantos) {
  const double n = 1e-9;
  for (double a : kAlphas) {
    SCOPED_TRACE("alpha = " + std::to_string(a));
    const th::ReducedCoefficients r = th::reduced_coefficients(n, a);
    const double cs = 32.0 * (1 - a) * (1 - 2 * a * a) / (81 - 17 * a + 30 * a * a * (1 - a));
    const double zeta = 5.0 / 12.0 * (1 - a * a) * (1 + 3 * cs / 32);
    const double nu1 = (3 - a) * (1 + a) / 4.0 * (1 - cs / 64);
    const double nu2 = (1 + a) / 3.0 * (1 + 33.0 * (1 - a) / 16.0 + (19 - 3 * a) * cs / 1024);
    const double eta = 1.0 / (nu1 - zeta / 2);
    const double kappa = 2.0 / 3.0 * (1 + cs) / (nu2 - 2 * zeta);
    const double mu = 2.0 * (zeta * kappa + cs / 3.0) / (2 * nu2 - 3 * zeta);
    const double tol = 1e-8;
    EXPECT_NEAR(r.chi, 1.0, tol);
    EXPECT_NEAR(r.cstar, cs, 1e-15);
    EXPECT_NEAR(r.zeta_star, zeta, tol * std::max(zeta, 1.0));
    EXPECT_NEAR(r.eta_star, eta, tol * eta);
    EXPECT_NEAR(r.kappa_star, kappa, tol * kappa);
    EXPECT_NEAR(r.mu_star, mu, tol * std::max(std::abs(mu), 1.0));
    EXPECT_NEAR(r.gamma_star, 0.0, tol);
    EXPECT_NEAR(r.pstar, 1.0, tol);
    EXPECT_NEAR(r.zeta_U, 0.0, tol);
  }
  // Elastic and dilute: eta = eta0, kappa = kappa0 exactly in the first Sonine approximation.
  const th::ReducedCoefficients e = th::reduced_coefficients(n, 1.0);
  EXPECT_NEAR(e.eta_star, 1.0, 1e-8);
  EXPECT_NEAR(e.kappa_star, 1.0, 1e-8);
}

// Carnahan-Starling contact value and its derivative against a centred difference
// (h = 1e-5: truncation ~h^2 ~ 1e-10, rounding ~1e-16/h ~ 1e-11; tolerance 1e-8 relative).
TEST(TheoryEnskog, ContactValueDerivative) {
  for (double n : kDensities) {
    const double h = 1e-5 * n;
    const double phi = pi * n / 6, dphi = pi * h / 6;
    const double fd =
        (th::reduced_coefficients(n + h, 0.7).chi - th::reduced_coefficients(n - h, 0.7).chi) /
        (2 * dphi);
    const th::ReducedCoefficients r = th::reduced_coefficients(n, 0.7);
    EXPECT_NEAR(r.phi, phi, 1e-15);
    EXPECT_NEAR(r.dchi_dphi, fd, 1e-8 * r.dchi_dphi);
  }
}

// Analytic (forward-mode) n- and T-derivatives of every coefficient against centred finite
// differences. Step h = 1e-4 x: truncation error ~ h^2 f'''/6 ~ 1e-9 relative and rounding
// ~ eps f / h ~ 1e-12 relative, both far inside the 1e-6 relative tolerance the derivatives are
// held to (docs/theory.md section 1). Coefficients that do not depend on a variable (c*, chi and
// zeta_U on T) must give exactly zero.
TEST(TheoryEnskog, DerivativesMatchCentredDifferences) {
  using Getter = std::function<double(const th::Coefficients&)>;
  const std::vector<std::pair<std::string, Getter>> fields = {
      {"chi", [](const th::Coefficients& c) { return c.chi; }},
      {"cstar", [](const th::Coefficients& c) { return c.cstar; }},
      {"p", [](const th::Coefficients& c) { return c.p; }},
      {"eta", [](const th::Coefficients& c) { return c.eta; }},
      {"gamma", [](const th::Coefficients& c) { return c.gamma; }},
      {"kappa", [](const th::Coefficients& c) { return c.kappa; }},
      {"mu", [](const th::Coefficients& c) { return c.mu; }},
      {"zeta0", [](const th::Coefficients& c) { return c.zeta0; }},
      {"zeta_U", [](const th::Coefficients& c) { return c.zeta_U; }},
  };
  for (double n : {0.05, 0.25, 0.6, 1.0}) {
    for (double a : {0.3, 0.6, 0.7, 0.9, 0.999}) {
      for (double T : {0.3, 1.0, 4.0}) {
        const th::CoefficientsWithDerivatives d = th::enskog_coefficients_with_derivatives(n, T, a);
        const double hn = 1e-4 * n, hT = 1e-4 * T;
        const th::Coefficients np = th::enskog_coefficients(n + hn, T, a);
        const th::Coefficients nm = th::enskog_coefficients(n - hn, T, a);
        const th::Coefficients Tp = th::enskog_coefficients(n, T + hT, a);
        const th::Coefficients Tm = th::enskog_coefficients(n, T - hT, a);
        for (const auto& [name, get] : fields) {
          SCOPED_TRACE(name + " at n = " + std::to_string(n) + ", alpha = " + std::to_string(a) +
                       ", T = " + std::to_string(T));
          const double v = get(d.value);
          // Dual and plain arithmetic round differently: a few ulps.
          EXPECT_NEAR(v, get(th::enskog_coefficients(n, T, a)), 1e-14 * std::abs(v));
          const double fd_n = (get(np) - get(nm)) / (2 * hn);
          const double fd_T = (get(Tp) - get(Tm)) / (2 * hT);
          // Relative to the derivative, with a floor at the natural scale |f|/x for derivatives
          // that are (nearly) zero.
          EXPECT_NEAR(get(d.d_density), fd_n,
                      1e-6 * std::abs(get(d.d_density)) + 1e-12 * std::abs(v) / n);
          EXPECT_NEAR(get(d.d_temperature), fd_T,
                      1e-6 * std::abs(get(d.d_temperature)) + 1e-12 * std::abs(v) / T);
        }
        EXPECT_EQ(d.d_temperature.cstar, 0.0);
        EXPECT_EQ(d.d_temperature.chi, 0.0);
        EXPECT_EQ(d.d_temperature.zeta_U, 0.0);
        EXPECT_EQ(d.d_density.cstar, 0.0);
      }
    }
  }
}

// The cooling rate's density derivative is what fixes g1 in mu*:
// n d zeta0/dn = zeta0 (1 + phi d ln chi/d phi). Exact identity; tolerance 1e-13 relative.
TEST(TheoryEnskog, CoolingRateDensityDerivativeIdentity) {
  for (double n : kDensities) {
    const th::CoefficientsWithDerivatives d = th::enskog_coefficients_with_derivatives(n, 1.0, 0.7);
    const th::ReducedCoefficients r = th::reduced_coefficients(n, 0.7);
    const double expected = d.value.zeta0 * (1.0 + r.phi * r.dchi_dphi / r.chi);
    EXPECT_NEAR(n * d.d_density.zeta0, expected, 1e-13 * expected);
  }
}

// Scaling with T: eta, gamma, kappa ~ sqrt(T), zeta0 ~ sqrt(T), p ~ T, mu ~ T^(3/2).
TEST(TheoryEnskog, TemperatureScaling) {
  const th::Coefficients a = th::enskog_coefficients(0.25, 1.0, 0.7);
  const th::Coefficients b = th::enskog_coefficients(0.25, 4.0, 0.7);
  EXPECT_NEAR(b.eta, 2 * a.eta, 1e-14);
  EXPECT_NEAR(b.gamma, 2 * a.gamma, 1e-14);
  EXPECT_NEAR(b.kappa, 2 * a.kappa, 1e-13);
  EXPECT_NEAR(b.zeta0, 2 * a.zeta0, 1e-14);
  EXPECT_NEAR(b.p, 4 * a.p, 1e-14);
  EXPECT_NEAR(b.mu, 8 * a.mu, 1e-12);
  EXPECT_EQ(b.zeta_U, a.zeta_U);
}

TEST(TheoryEnskog, RejectsInvalidStates) {
  EXPECT_THROW(th::enskog_coefficients(0.0, 1.0, 0.7), std::invalid_argument);
  EXPECT_THROW(th::enskog_coefficients(-1.0, 1.0, 0.7), std::invalid_argument);
  EXPECT_THROW(th::enskog_coefficients(2.0, 1.0, 0.7), std::invalid_argument);  // phi > 1
  EXPECT_THROW(th::enskog_coefficients(0.25, 0.0, 0.7), std::invalid_argument);
  EXPECT_THROW(th::enskog_coefficients(0.25, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(th::enskog_coefficients(0.25, 1.0, 1.2), std::invalid_argument);
  EXPECT_NO_THROW(th::enskog_coefficients(0.25, 1.0, 1.0));
}

// The study's state, n = 0.25, T = 1, alpha = 0.7 (the numbers docs/theory.md quotes; they were
// cross-checked against an independent Python transcription of docs/theory.md section 1). 1e-7
// relative.
TEST(TheoryEnskog, StudyStateValues) {
  const th::Coefficients c = th::enskog_coefficients(0.25, 1.0, 0.7);
  EXPECT_NEAR(c.chi, 1.4236161, 1e-7);
  EXPECT_NEAR(c.eta, 0.23876777, 1e-7);
  EXPECT_NEAR(c.kappa, 1.0726766, 1e-6);
  EXPECT_NEAR(c.mu, 1.6666583, 1e-6);
  EXPECT_NEAR(c.zeta0, 0.42906500, 1e-7);
  EXPECT_NEAR(c.zeta_U, -0.18868194, 1e-7);
}
