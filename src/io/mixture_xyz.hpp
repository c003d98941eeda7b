#pragma once
// A mixture's state from an extended XYZ frame with a radius column (docs/mixtures.md): the
// diameters are twice the radii, the masses diameter^mass_exponent (3: one material), and the
// species labels k of the names S<k> that granshear writes for mixtures (-1 for other names).
// The frame must be a valid state otherwise (io/xyz.hpp); the engine checks that no pair
// overlaps at its own contact distance.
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
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = 2 * f.radius[i];
    if (!(d > 0)) {
      throw XyzError("xyz: grain " + std::to_string(i) + " has radius " +
                     std::to_string(f.radius[i]) + "; a mixture's radii must be > 0");
    }
    st.diameter.push_back(d);
    st.mass.push_back(std::pow(d, mass_exponent));
    std::int32_t label = -1;
    if (i < f.species.size()) {
      const std::string& name = f.species[i];
      if (name.size() > 1 && name[0] == 'S' &&
          name.find_first_not_of("0123456789", 1) == std::string::npos && name.size() < 10) {
        label = static_cast<std::int32_t>(std::stol(name.substr(1)));
      }
    }
    st.species.push_back(label);
  }
  return st;
}

}  // namespace granshear::io
