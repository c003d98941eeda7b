#pragma once
// Theory for hard-sphere mixtures (docs/mixtures.md section 4), used by the physics tests:
// - the Boublik-Mansoori-Carnahan-Starling-Leland (BMCSL) equation of state and the pair
//   correlation at contact of Boublik / Grundke-Henderson (the one consistent with BMCSL's
//   compressibility factor), with xi_k = (pi/6) sum_s n_s d_s^k:
//     P / T = (6/pi) [xi_0/(1 - xi_3) + 3 xi_1 xi_2/(1 - xi_3)^2 + (3 - xi_3) xi_2^3/(1 - xi_3)^3],
//     chi_ij = 1/(1 - xi_3) + 3 D xi_2/(1 - xi_3)^2 + 2 D^2 xi_2^2/(1 - xi_3)^3,
//     D = d_i d_j / (d_i + d_j);
//   both reduce to Carnahan-Starling for one species.
// - the homogeneous cooling state of an inelastic mixture (Garzo & Dufty, Phys. Rev. E 60, 5706
//   (1999)): in the Maxwellian approximation (each species a Gaussian at its own temperature T_i)
//   the Enskog collision integral gives the cooling rate of species i,
//     zeta_i = sum_j (8/3) sqrt(2 pi) n_j chi_ij sigma_ij^2 (1 + alpha_ij) mu_ij s_ij^3
//              [mu_ji (1 - alpha_ij)/2 + (T_i - T_j) / ((m_i + m_j) s_ij^2)] / T_i,
//   with mu_ij = m_i m_j/(m_i + m_j) the reduced mass, mu_ji = m_j/(m_i + m_j), and
//   s_ij^2 = T_i/m_i + T_j/m_j the variance of one component of the relative velocity.
//   (Derivation: the energy of i changes in a collision by
//   -m_i mu_ji (1 + alpha) (n.g)[mu_ji (1 - alpha)/2 (n.g) + n.G] with G the centre-of-mass
//   velocity, whose mean given g is g (T_i - T_j)/((m_i + m_j) s^2); the angular integral of
//   (n.g)^3 over the approaching hemisphere is pi g^3 / 2 and <g^3> = 8 sqrt(2/pi) s^3.)
//   For one species this is Enskog's (4/3) sqrt(pi) (1 - alpha^2) n sigma^2 chi sqrt(T/m).
//   In the HCS all temperatures decay at one rate: the ratio gamma = T_1/T_2 solves
//   zeta_1(gamma) = zeta_2(gamma), which does not depend on the overall temperature.
#include <cmath>
#include <stdexcept>
#include <vector>

namespace granshear::theory {

struct MixtureSpecies {
  double n = 0;  // number density
  double d = 1;  // diameter
  double m = 1;  // mass
};

inline double bmcsl_xi(const std::vector<MixtureSpecies>& sp, int k) {
  double x = 0;
  for (const auto& s : sp) x += s.n * std::pow(s.d, k);
  return M_PI / 6.0 * x;
}

// P / T (pressure over temperature).
inline double bmcsl_pressure_over_t(const std::vector<MixtureSpecies>& sp) {
  const double x0 = bmcsl_xi(sp, 0), x1 = bmcsl_xi(sp, 1), x2 = bmcsl_xi(sp, 2),
               x3 = bmcsl_xi(sp, 3);
  const double e = 1 - x3;
  return 6.0 / M_PI * (x0 / e + 3 * x1 * x2 / (e * e) + (3 - x3) * x2 * x2 * x2 / (e * e * e));
}

// Compressibility factor P / (n T).
inline double bmcsl_compressibility(const std::vector<MixtureSpecies>& sp) {
  double n = 0;
  for (const auto& s : sp) n += s.n;
  return bmcsl_pressure_over_t(sp) / n;
}

inline double bmcsl_contact(const std::vector<MixtureSpecies>& sp, std::size_t i, std::size_t j) {
  const double x2 = bmcsl_xi(sp, 2), x3 = bmcsl_xi(sp, 3);
  const double e = 1 - x3;
  const double D = sp[i].d * sp[j].d / (sp[i].d + sp[j].d);
  return 1 / e + 3 * D * x2 / (e * e) + 2 * D * D * x2 * x2 / (e * e * e);
}

// Maxwellian-approximation cooling rate of species i at the temperatures T (one per species),
// one restitution coefficient alpha for every pair.
inline double mixture_cooling_rate(const std::vector<MixtureSpecies>& sp,
                                   const std::vector<double>& T, double alpha, std::size_t i) {
  double z = 0;
  for (std::size_t j = 0; j < sp.size(); ++j) {
    const double mi = sp[i].m, mj = sp[j].m, M = mi + mj;
    const double sig = 0.5 * (sp[i].d + sp[j].d);
    const double s2 = T[i] / mi + T[j] / mj;
    const double s3 = s2 * std::sqrt(s2);
    const double mu = mi * mj / M, mu_ji = mj / M;
    z += 8.0 / 3.0 * std::sqrt(2 * M_PI) * sp[j].n * bmcsl_contact(sp, i, j) * sig * sig *
         (1 + alpha) * mu * s3 * (mu_ji * (1 - alpha) / 2 + (T[i] - T[j]) / (M * s2)) / T[i];
  }
  return z;
}

// HCS temperature ratio T_1 / T_2 of a binary mixture (bisection on zeta_1 - zeta_2).
inline double hcs_temperature_ratio(const std::vector<MixtureSpecies>& sp, double alpha) {
  if (sp.size() != 2) throw std::invalid_argument("hcs_temperature_ratio: two species");
  auto f = [&](double g) {
    const std::vector<double> T{g, 1.0};
    return mixture_cooling_rate(sp, T, alpha, 0) - mixture_cooling_rate(sp, T, alpha, 1);
  };
  double lo = 1e-3, hi = 1e3;
  double flo = f(lo);
  for (int it = 0; it < 200; ++it) {
    const double mid = std::sqrt(lo * hi);
    const double fm = f(mid);
    if ((fm < 0) == (flo < 0)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
  }
  return std::sqrt(lo * hi);
}

}  // namespace granshear::theory
