#pragma once
// Eigen-decomposition of the linear operator M(k) (theory/linear_operator.hpp), with every mode
// assigned to a physical branch:
//   shear_x  transverse wave of u_x (flow direction), eigenvalue -nu k^2, eigenvector along u_x;
//   shear_y  transverse wave of u_y (gradient direction), also -nu k^2. For a != 0 the shear block
//            is a Jordan block: shear_y is the generalised eigenvector, (M - lambda) v_y = -a v_x,
//            the u_y -> u_x (lift-up) coupling of the non-normal operator;
//   heat     the real longitudinal root with the largest real part: the isobaric density-
//            temperature (heat / clustering) mode, the one that grows for k < k_c;
//   sound+, sound-  the other two longitudinal roots: a propagating sound pair (sound+ with
//            Im lambda > 0) where they are complex; where both are real (overdamped, e.g. at small
//            k, where sound- is the relaxation of temperature at rate zeta0) sound+ is the larger.
#include <array>
#include <string>
#include <string_view>

#include "theory/linear_operator.hpp"

namespace granshear::theory {

enum class Branch : int { shear_x = 0, shear_y = 1, sound_plus = 2, sound_minus = 3, heat = 4 };
inline constexpr int kNumBranches = 5;
inline constexpr std::array<Branch, kNumBranches> kAllBranches = {
    Branch::shear_x, Branch::shear_y, Branch::sound_plus, Branch::sound_minus, Branch::heat};

// "shear_x", "shear_y", "sound+", "sound-", "heat".
std::string_view branch_name(Branch b);

struct Mode {
  Branch branch = Branch::shear_x;
  Complex eigenvalue;
  // (dn, dT, du_x, du_y, du_z), unit length in thermal units (dn/n, dT/T, du/sqrt(T)).
  Vector5c vector;
  // For a generalised eigenvector: (M - lambda) vector = chain * (vector of shear_x).
  bool generalized = false;
  double chain = 0.0;
};

struct Spectrum {
  double k = 0.0;
  std::array<Mode, kNumBranches> modes;  // indexed by Branch
  const Mode& operator[](Branch b) const { return modes[static_cast<std::size_t>(b)]; }
  // Largest real part over all five modes (the growth rate; negative: all perturbations decay).
  double growth_rate() const;
};

// The scales that make each field dimensionless: (n, T, sqrt T, sqrt T, sqrt T).
Eigen::Matrix<double, 5, 1> thermal_scales(const LinearizedHydrodynamics& op);

Spectrum spectrum(const LinearizedHydrodynamics& op, double k);

// One line on the mode's physical character (propagating / overdamped, growing / decaying, which
// fields it moves).
std::string describe(const Mode& mode, const LinearizedHydrodynamics& op);

}  // namespace granshear::theory
