#pragma once
// Initial states of size-polydisperse mixtures (docs/mixtures.md), which no lattice gives:
// random non-overlapping placement at a low packing fraction, then Lubachevsky-Stillinger
// compression inside the event-driven engine (EventEngine<ConstantAlpha, Mixture> with growing
// diameters, elastic collisions at the growing contact distance, the temperature restored after
// every stage) up to the target packing fraction. Also the mixture's temperatures.
#include <cstdint>
#include <vector>

#include "engine/system_state.hpp"

namespace granshear {

// Packing fraction sum_i pi d_i^3 / 6 / L^3 (identical unit spheres if s.diameter is empty).
double packing_fraction(const SystemState& s);

// N spheres of the given diameters and masses (and species labels, may be empty) placed at
// random without overlap in a cube of side L, by random sequential insertion from the largest
// to the smallest sphere (at most `tries_per_sphere` attempts each; throws std::runtime_error
// naming the packing reached when a sphere finds no room). Velocities zero.
SystemState random_placement(const std::vector<double>& diameter, const std::vector<double>& mass,
                             const std::vector<std::int32_t>& species, double L, std::uint64_t seed,
                             int tries_per_sphere = 10000);

// Maxwell velocities for masses s.mass (variance T / m_i per component), zero total momentum,
// rescaled so that sum m_i |V_i|^2 = 3 (N - 1) T exactly. The shear profile is kept as in
// maxwell_velocities().
void mixture_velocities(SystemState& s, double temperature, std::uint64_t seed);

// Temperature sum m_i |V_i|^2 / (3 (N - 1)) about the imposed profile (masses 1 if s.mass is
// empty), and the same with the N - 1 replaced by N_s for the spheres of one species
// (sum over species s of m_i |V_i|^2 / (3 N_s)).
double mixture_temperature(const SystemState& s);
double species_temperature(const SystemState& s, std::int32_t species);

struct GrowthOptions {
  double temperature = 1.0;  // restored after every stage
  // Relative growth rate of the diameters per unit time: d(d_i)/dt = rate d_i(stage start).
  // Slower is closer to equilibrium; 0.05 at T = 1 is a fraction of the thermal speed.
  double rate = 0.05;
  double stage = 0.02;  // relative growth per stage (velocities rescaled after each)
  // Collisions allowed per sphere for the whole compression; more means the growth jammed.
  double max_collisions_per_sphere = 20000;
  std::uint64_t seed = 1;
};

struct GrowthReport {
  double packing = 0;            // reached (the target on success)
  std::uint64_t collisions = 0;  // during the growth
  int stages = 0;
  double min_gap_ratio = 0;  // min over pairs of distance / contact distance at the end
                             // (N <= 4000; NaN for larger N: O(N^2))
};

// Compress s (no shear, diameters and masses set) by Lubachevsky-Stillinger growth to the
// packing fraction `target`, in place (positions, velocities and diameters change; time and
// the collision count restart at zero). Throws std::runtime_error if the budget runs out first
// (the packing cannot be reached at this rate).
GrowthReport grow_to_packing(SystemState& s, double target, const GrowthOptions& opt = {});

// The packing fraction of the random placement that the growth starts from (random sequential
// insertion reaches about 0.3 for spheres of one size: 0.1 never runs out of room).
inline constexpr double kPlacementPacking = 0.1;

// The whole protocol: spheres of the given (final) diameters and masses in the cube whose side
// gives the packing fraction `packing`, placed at random at min(packing, kPlacementPacking) with
// the diameters scaled down, Maxwell velocities at opt.temperature, then grown to `packing`
// (report filled if given). Throws std::runtime_error if the growth jams first.
SystemState compressed_mixture(const std::vector<double>& diameter, const std::vector<double>& mass,
                               const std::vector<std::int32_t>& species, double packing,
                               const GrowthOptions& opt = {}, GrowthReport* report = nullptr);

// The largest packing fraction the growth is documented to reach (docs/mixtures.md): above it a
// Lubachevsky-Stillinger compression at a finite rate jams (random close packing is 0.64 for
// identical spheres).
inline constexpr double kMaxGrowthPacking = 0.6;

// Smallest ratio of pair distance to contact distance (d_i + d_j)/2 over all pairs of a
// synchronized state (Lees-Edwards minimum image), every pair checked (O(N^2)): < 1 means an
// overlap.
double min_gap_ratio(const SystemState& s);

}  // namespace granshear
