#pragma once
// The hard-sphere phase diagram in the units sigma = 1: the one definition of the density range
// that the configuration (io/config.cpp) and the theory command (apps/cmd_theory.cpp) accept,
// and of the fluid-solid coexistence that both warn about.
//
// Freezing and melting packing fractions of elastic hard spheres: phi_f = 0.494 and
// phi_m = 0.545 (Hoover & Ree, J. Chem. Phys. 49, 3609 (1968)). Above phi_f the equilibrium state
// is (partly) an FCC crystal: a lattice started there need not melt, and the fluid's Enskog
// coefficients (docs/theory.md) do not describe it.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace granshear {

inline constexpr double kFreezingPackingFraction = 0.494;
inline constexpr double kMeltingPackingFraction = 0.545;

constexpr double packing_fraction(double density) {
  return std::numbers::pi * density / 6.0;
}
constexpr double density_from_packing_fraction(double phi) {
  return 6.0 * phi / std::numbers::pi;
}

// Number densities n sigma^3 of the freezing (0.943) and melting (1.041) points.
inline constexpr double kFreezingDensity = density_from_packing_fraction(kFreezingPackingFraction);
inline constexpr double kMeltingDensity = density_from_packing_fraction(kMeltingPackingFraction);

// Largest number density accepted anywhere (runs, sweeps, theory): n = 1.2, phi = 0.628, just
// below random close packing (phi = 0.64, n = 1.2223) where the contact value diverges in
// practice and no fluid exists.
inline constexpr double kMaxDensity = 1.2;

// True for a density in the accepted range (0, kMaxDensity].
constexpr bool density_allowed(double density) {
  return density > 0.0 && density <= kMaxDensity;
}

// Empty below the freezing density; otherwise one sentence (no trailing newline) that says the
// hard-sphere fluid freezes at this density.
inline std::string freezing_warning(double density) {
  if (!(density > kFreezingDensity)) return {};
  const double phi = packing_fraction(density);
  char n_text[32], phi_text[32];  // shortest round-trip text, as io/number_format.hpp writes
  *std::to_chars(n_text, n_text + sizeof n_text - 1, density).ptr = '\0';
  *std::to_chars(phi_text, phi_text + sizeof phi_text - 1, std::round(phi * 1000) / 1000).ptr =
      '\0';
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "density n sigma^3 = %s (packing fraction %s) is above the hard-sphere "
                "freezing density n = %.4g (phi = %.3g)%s: the equilibrium state is %s, a "
                "lattice started there need not melt, and the fluid (Enskog) theory does not "
                "apply",
                n_text, phi_text, kFreezingDensity, kFreezingPackingFraction,
                density > kMeltingDensity ? " and the melting density n = 1.041 (phi = 0.545)" : "",
                density > kMeltingDensity ? "an FCC crystal" : "fluid-solid coexistence");
  return buf;
}

}  // namespace granshear
