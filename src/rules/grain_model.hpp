#pragma once
// The grain model: what a sphere is, beside how its collisions lose normal energy (the collision
// rules of rules/registry.hpp). The engine is templated on it, EventEngine<Rule, Model>, so the
// choice is made at compile time and the smooth model pays nothing for the others: no angular
// velocity array exists, no branch is taken in its event loop.
//
//   SmoothSpheres  identical smooth spheres (the default): a collision changes only the normal
//                  part of the relative velocity (docs/model.md section 1).
//   RoughSpheres   identical rough spheres with a moment of inertia I = q m sigma^2 / 4 and a
//                  coefficient of tangential restitution beta in [-1, 1]: a collision also
//                  reverses and shrinks the tangential part of the relative velocity of the two
//                  surfaces at the contact point (docs/rough-spheres.md):
//                    n.g' = -alpha n.g,   n x g' = -beta n x g,
//                  beta = -1 is smooth (the spins never change), beta = +1 perfectly rough.
//   SmoothDisks    identical smooth hard disks in d = 2 (docs/two-dimensions.md): the smooth rule
//                  in the x-y plane. Positions and velocities stay 3-vectors with z = 0 exactly
//                  (a contact normal then has n_z = 0, so v_z stays 0 exactly); the engine's cell
//                  grid has no z axis. The dimension is a compile-time constant, kDimension.
//   Mixture        smooth spheres of per-grain diameter d_i and mass m_i (docs/mixtures.md): a
//                  pair touches at the contact distance (d_i + d_j)/2 and exchanges the
//                  mass-weighted impulse (reduced mass); the sizes live in arrays that only this
//                  model has. Optionally all diameters grow at a common relative rate
//                  (Lubachevsky-Stillinger compression, engine/growth.hpp).
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace granshear {

struct SmoothSpheres {
  static constexpr bool kRough = false;
  static constexpr bool kMixture = false;
  static constexpr std::string_view name = "smooth";
  friend bool operator==(const SmoothSpheres&, const SmoothSpheres&) = default;
};

// Smooth hard disks, d = 2.
struct SmoothDisks {
  static constexpr bool kRough = false;
  static constexpr bool kMixture = false;
  static constexpr int kDimension = 2;
  static constexpr std::string_view name = "smooth disks";
  friend bool operator==(const SmoothDisks&, const SmoothDisks&) = default;
};

// The dimension of a grain model: its kDimension, 3 for a model without one (spheres).
template <class Model>
inline constexpr int model_dimension = 3;
template <class Model>
requires requires {
  Model::kDimension;
}
inline constexpr int model_dimension<Model> = Model::kDimension;

struct RoughSpheres {
  static constexpr bool kRough = true;
  static constexpr bool kMixture = false;
  static constexpr std::string_view name = "rough";
  double beta = 1.0;       // tangential restitution, [-1, 1]
  double inertia_q = 0.4;  // I = q m sigma^2 / 4; 2/5 for a solid sphere (allowed: (0, 2/3])
  friend bool operator==(const RoughSpheres&, const RoughSpheres&) = default;

  // Allowed values (the configuration reader and the engine both check them).
  static constexpr double kMinQ = 0.0, kMaxQ = 2.0 / 3.0;  // q in (0, 2/3]: a thin shell is 2/3
  static constexpr bool beta_allowed(double b) { return b >= -1.0 && b <= 1.0; }
  static constexpr bool q_allowed(double q) { return q > kMinQ && q <= kMaxQ; }
  // The first bad parameter with what is allowed, if any.
  std::optional<std::pair<std::string_view, std::string>> problem() const {
    if (!beta_allowed(beta)) return std::pair{std::string_view("beta"), "must be in [-1, 1]"};
    if (!q_allowed(inertia_q)) {
      return std::pair{std::string_view("inertia_q"),
                       "must be in (0, 2/3] (I = q m sigma^2 / 4: 2/5 solid sphere, 2/3 thin "
                       "shell, smaller for mass concentrated at the centre)"};
    }
    return std::nullopt;
  }
};

// The sizes and masses themselves are per grain and come with the state (SystemState::diameter,
// SystemState::mass); the model holds what is common to all grains.
struct Mixture {
  static constexpr bool kRough = false;
  static constexpr bool kMixture = true;
  static constexpr std::string_view name = "mixture";
  // Lubachevsky-Stillinger growth: every diameter grows as d_i(t) = d_i(t0) (1 + growth (t - t0)),
  // t0 the time the engine starts; 0: fixed sizes (the ordinary mixture).
  double growth = 0.0;
  // The largest diameter the run will reach (the cell grid is sized by it); 0: the largest
  // diameter of the initial state. A growing run must give it (engine/growth.hpp does).
  double grid_diameter = 0.0;
  friend bool operator==(const Mixture&, const Mixture&) = default;

  std::optional<std::pair<std::string_view, std::string>> problem() const {
    if (!(growth >= 0)) return std::pair{std::string_view("growth"), "must be >= 0"};
    if (!(grid_diameter >= 0)) return std::pair{std::string_view("grid_diameter"), "must be >= 0"};
    return std::nullopt;
  }
};

}  // namespace granshear
