#pragma once
// A mixture's state from an extended XYZ frame with a radius column (docs/mixtures.md): the
// diameters are twice the radii; the masses from the masses:R:1 (or mass:R:1) column that
// granshear writes for mixtures, else diameter^mass_exponent (3: one material); the species
// labels from the species_index:I:1 column, else k of species names S<k> (the names of
// earlier granshear files), else -1. The frame must be a valid state otherwise (io/xyz.hpp);
// the run checks that no pair overlaps at its own contact distance.
#include <cmath>
#include <string>

#include "engine/system_state.hpp"
#include "io/error.hpp"
#include "io/xyz.hpp"

namespace granshear::io {

inline SystemState mixture_state_from_xyz(const XyzFrame& f, double mass_exponent = 3.0) {
  const Snapshot& s = f.snapshot;
  if (f.radius.size() != s.size()) {
    throw XyzError("xyz: a mixture needs a radius column (radius:R:1), one radius per grain");
  }
  SystemState st;
  st.L = s.L;
  st.shear_rate = s.shear_rate;
  st.strain = s.L > 0 ? s.offset / s.L : 0.0;
  st.time = s.time;
  st.collisions = s.collisions;
  st.r = s.r;
  st.v = s.v;
  st.image = s.image;
  const bool masses = f.mass.size() == s.size();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = 2 * f.radius[i];
    if (!(d > 0)) {
      throw XyzError("xyz: grain " + std::to_string(i) + " has radius " +
                     std::to_string(f.radius[i]) + "; a mixture's radii must be > 0");
    }
    if (masses && !(f.mass[i] > 0)) {
      throw XyzError("xyz: grain " + std::to_string(i) + " has mass " + std::to_string(f.mass[i]) +
                     "; masses must be > 0");
    }
    st.diameter.push_back(d);
    st.mass.push_back(masses ? f.mass[i] : std::pow(d, mass_exponent));
    std::int32_t label = -1;
    if (f.species_index.size() == s.size()) {
      label = f.species_index[i] >= 0 ? f.species_index[i] : -1;
    } else if (i < f.species.size()) {
      const std::string& name = f.species[i];
      if (name.size() > 1 && name[0] == 'S' &&
          name.find_first_not_of("0123456789", 1) == std::string::npos && name.size() < 10) {
        label = static_cast<std::int32_t>(std::stol(name.substr(1)));
      }
    }
    st.species.push_back(label);
  }
  // A continuous distribution has no labels: no species rows at all.
  bool any = false;
  for (std::int32_t k : st.species) any = any || k >= 0;
  if (!any) st.species.clear();
  return st;
}

}  // namespace granshear::io
