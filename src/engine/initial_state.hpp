#pragma once
// Initial states: the face-centred cubic lattice of the study, Maxwell velocities with zero total
// momentum and exactly the requested temperature, and the imposed shear profile.
#include <cstdint>
#include <optional>
#include <utility>

#include "core/disk_lattice.hpp"
#include "engine/system_state.hpp"

namespace granshear {

// M with N = 4 M^3, or nothing if N is not of that form.
std::optional<int> fcc_cells(std::int64_t n);

// N = 4 M^3 spheres on an FCC lattice filling a cube of density n (positions in [-L/2, L/2)^3,
// offset from the faces by a quarter lattice cell). Throws if N is not 4 M^3 or the density
// exceeds FCC close packing (sqrt(2)).
SystemState fcc_lattice(std::int64_t n, double density);

// Hard disks (d = 2, docs/two-dimensions.md): N disks in a square box of side L = sqrt(N / n)
// (n the number density, disks per sigma^2), z = 0 exactly.
// Hexagonal: the M_x x M_y lattice of hexagonal_cells(N) (core/disk_lattice.hpp); throws if N has
// none or its disks would overlap. Square: N = M^2; throws unless N is a square and n < 1. Both
// are offset from the edges by a quarter cell.
SystemState hexagonal_lattice(std::int64_t n, double density);
SystemState square_lattice(std::int64_t n, double density);

// Gaussian velocities from the seed, total momentum removed, rescaled so that
// sum |V|^2 = 3 (N - 1) T exactly (N - 1 degrees of freedom per direction). Any existing shear
// profile is kept (velocities are peculiar velocities about v_x = a y).
// In d = 2 (dimension 2) only v_x and v_y are drawn (v_z = 0 exactly) and
// sum |V|^2 = 2 (N - 1) T.
void maxwell_velocities(SystemState& s, double temperature, std::uint64_t seed, int dimension = 3);

// Rough spheres: Gaussian angular velocities from the seed (a stream of its own, so the
// translational velocities of the same seed are unchanged), rescaled so that
// I sum |w|^2 = 3 N T_rot exactly (the mean spin is not removed: it is not conserved).
// inertia = I = q m sigma^2 / 4 > 0; T_rot = 0 gives no spin at all.
void maxwell_spins(SystemState& s, double rotational_temperature, double inertia,
                   std::uint64_t seed);

// Rotational temperature I sum |w|^2 / (3 N) (0 without spins).
double spin_temperature(const SystemState& s, double inertia);

// Change the imposed shear rate to `a`, keeping every sphere's peculiar velocity:
// v_x += (a - a_old) y.
void set_shear_rate(SystemState& s, double a);

// Temperature relative to the imposed profile, with N - 1 degrees of freedom per direction
// (d directions: 3 for spheres, 2 for disks).
double profile_temperature(const SystemState& s, int dimension = 3);

}  // namespace granshear
