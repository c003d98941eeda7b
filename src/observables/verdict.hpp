#pragma once
// The stability verdict, one rule applied identically to every run (issue 5; docs/model.md section
// 3).
//
// Input: series over the production window, sampled at equal intervals, all dimensionless:
//   T            the study's temperature (relative to a y)
//   ux_thermal   |u_x(k1)| / sqrt(T)       (k1 = 2 pi / L, fourier_modes.hpp normalisation)
//   density      |n(k1)| / n               (relative density mode)
//   temperature  |T(k1)| / T               (relative temperature mode)
// and N. Floors (ideal, fourier_modes.hpp) in these units: 2/sqrt(N) for ux and density,
// 2 sqrt(2/3)/sqrt(N) for the temperature mode (2 sqrt(2/d)/sqrt(N) in d dimensions: 2/sqrt(N)
// for disks). Empty series switch their sub-criterion off.
//
// Rule: unstable  iff  FLOW  and  (DENSITY or TEMPERATURE_MODE or UNSTEADY_T), where
//   FLOW: the fraction of samples with ux_thermal > kUxThermalThreshold is at least
//         kSustainedFraction;
//   DENSITY: the fraction with density > kModeFloorMultiple * floor_n is at least
//         kSustainedFraction;
//   TEMPERATURE_MODE: the fraction with temperature > kModeFloorMultiple * floor_T is at least
//         kSustainedFraction;
//   UNSTEADY_T: the relative std of T over the window exceeds
//         max(kTRelStdMin, kTRelStdNoiseMultiple * sqrt(2 / (3 N))) (sqrt(2 / (d N)) in d
//         dimensions).
// The reasoning behind each constant is at its definition and in docs/observables.md.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace granshear::observables {

// FLOW threshold. Uniform shear amplifies u_x(z) noise without any instability: u_y noise feeds
// u_x through -a u_y while both decay at nu k^2, which gives a stationary rms of about
// floor * sqrt(1 + (a / nu k^2)^2 / 2). With Navier-Stokes (Enskog) values at n = 0.25 this is
// ~0.25 sqrt(T) for both stable runs of the study (N = 13500, alpha = 0.9: a/(nu k^2) ~ 21,
// floor 0.017; N = 500, alpha = 0.7: a/(nu k^2) ~ 3.7, floor 0.089) -- 15 times the floor at
// N = 13500, which is why "above the floor" cannot be the criterion. 0.5 sqrt(T) is twice that
// amplified-noise level (Rayleigh statistics: a fraction exp(-4) ~ 2 % of the time above it, well
// under kSustainedFraction), 29 floors at N = 13500, and still reachable by saturated structure:
// a sine u_x mode of amplitude A adds A^2 / 6 to the study's T, so ux_thermal <= sqrt(6) ~ 2.45;
// 0.5 corresponds to A ~ 0.51 sqrt(T_thermal).
inline constexpr double kUxThermalThreshold = 0.5;
// DENSITY / TEMPERATURE_MODE: 10 floors in amplitude is a 100-fold enhancement of the
// corresponding structure factor, far beyond the enhancement of a damped (stable) heat /
// clustering mode except at the very edge of instability; the ideal-gas density floor is itself
// high by 1/sqrt(S(k)) ~ 1.7 for the liquid at n = 0.25, which makes the test conservative.
inline constexpr double kModeFloorMultiple = 10.0;
// "Sustained": the structure of the unstable runs comes and goes with the temperature cycle, so
// the criterion counts samples over the window rather than demanding a contiguous stretch; 10 %
// is five times the exp(-4) noise fraction and leaves room for the growth phase at the start.
inline constexpr double kSustainedFraction = 0.10;
// UNSTEADY_T: sqrt(2 / (3 N)) is the relative std of the kinetic temperature of N independent
// Maxwellian particles (chi^2 with 3 N degrees of freedom); five times it is far above steady-state
// noise at small N (0.18 at N = 500). For large N the floor of 5 % dominates: the slow
// contribution of amplified u_x noise to the study's T (A^2 / 6 ~ 0.01 at A ~ 0.25) is five times
// smaller, while the unstable runs show cycles of tens of per cent.
inline constexpr double kTRelStdMin = 0.05;
inline constexpr double kTRelStdNoiseMultiple = 5.0;

struct VerdictInput {
  std::size_t N = 0;
  std::span<const double> T;
  std::span<const double> ux_thermal;
  std::span<const double> density;
  std::span<const double> temperature;
  // 3: spheres; 2: hard disks (the modes are along y). The temperature floors use d degrees of
  // freedom: 2 sqrt(2/d)/sqrt(N) for the temperature mode, sqrt(2 / (d N)) for T's relative std.
  int dimension = 3;
};

struct StabilityVerdict {
  bool unstable = false;
  const char* verdict() const { return unstable ? "unstable" : "stable"; }

  std::size_t N = 0;
  double sustained_fraction = kSustainedFraction;
  // Temperature.
  std::size_t T_samples = 0;
  double T_mean = 0, T_relative_std = 0, T_relative_std_bound = 0;
  bool unsteady_T = false;
  // u_x mode in thermal units.
  std::size_t ux_samples = 0;
  double ux_floor = 0, ux_threshold = kUxThermalThreshold;
  double ux_fraction_above = 0, ux_max = 0, ux_rms = 0;
  bool flow_structure = false;
  // Density mode.
  std::size_t density_samples = 0;
  double density_floor = 0, density_threshold = 0;
  double density_fraction_above = 0, density_max = 0;
  bool density_structure = false;
  // Temperature mode.
  std::size_t temperature_samples = 0;
  double temperature_floor = 0, temperature_threshold = 0;
  double temperature_fraction_above = 0, temperature_max = 0;
  bool temperature_structure = false;

  std::string reason;  // one line: which criteria held
};

// Throws std::invalid_argument for N == 0. No other failure: empty series give false criteria.
StabilityVerdict stability_verdict(const VerdictInput& in);

// The rule in words, for reports (the same text for every run).
std::string_view stability_rule_text();

}  // namespace granshear::observables
