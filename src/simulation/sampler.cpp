#include "simulation/sampler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "observables/pressure.hpp"
#include "observables/temperature.hpp"

namespace granshear::simulation {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kTensor[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
double component(const Sym3& t, int c) {
  switch (c) {
    case 0:
      return t.xx;
    case 1:
      return t.yy;
    case 2:
      return t.zz;
    case 3:
      return t.xy;
    case 4:
      return t.xz;
    default:
      return t.yz;
  }
}
// Mode column stem: mode_ux for m = 1 (the study's k = 2 pi / L), mode_ux_m2 for harmonics.
std::string mode_stem(const char* field, int m) {
  std::string s = std::string("mode_") + field;
  if (m != 1) s += "_m" + std::to_string(m);
  return s;
}
}  // namespace

Sampler::Sampler(std::size_t n_particles, int profile_bins, int local_flow_bins,
                 std::vector<int> modes, bool rough, int dimension,
                 std::vector<std::int32_t> species)
    : n_(n_particles),
      rough_(rough),
      dimension_(dimension),
      species_(std::move(species)),
      local_(local_flow_bins, dimension),
      modes_(modes, dimension == 2 ? observables::ModeAxis::y : observables::ModeAxis::z,
             dimension),
      modes_y_({1}, observables::ModeAxis::y, dimension),
      profiles_(profile_bins, dimension) {
  names_ = {"T", "T_local"};
  for (const char* c : kTensor) names_.push_back(std::string("T") + c);
  for (const char* c : kTensor) names_.push_back(std::string("P") + c);
  for (const char* n : {"Z", "collision_rate", "dissipation_rate", "px", "py", "pz", "pec_px",
                        "shear_rate", "alpha", "strain_offset"}) {
    names_.push_back(n);
  }
  for (int f = 0; f < observables::kNumModeFields; ++f) {
    const char* field = observables::mode_field_name(static_cast<observables::ModeField>(f));
    for (int m : modes) {
      const std::string stem = mode_stem(field, m);
      for (const char* part : {"_re", "_im", "_amp", "_phase", "_floor"})
        names_.push_back(stem + part);
    }
  }
  // The m = 1 modes along y, after those along z (readers that index the z columns by position
  // are unaffected): which of the two stationary directions grows (docs/observables.md).
  for (int f = 0; f < observables::kNumModeFields; ++f) {
    const char* field = observables::mode_field_name(static_cast<observables::ModeField>(f));
    for (const char* part : {"_re", "_im", "_amp", "_phase", "_floor"})
      names_.push_back(std::string("mode_") + field + "_y" + part);
  }
  // Rough spheres (docs/output-formats.md): appended, so the smooth columns keep their places.
  if (rough_) {
    names_.push_back("T_rot");
    names_.push_back("beta");
  }
  // Mixtures with species (docs/output-formats.md): one temperature per species, appended.
  for (std::int32_t k : species_) names_.push_back(fmt::format("T_S{}", k));
  species_sum_.assign(species_.size(), 0.0);
  species_count_.assign(species_.size(), 0.0);
  values_.assign(names_.size(), kNaN);
}

std::vector<std::string> Sampler::columns() const {
  std::vector<std::string> c = {"collisions", "events", "time", "stage"};
  c.insert(c.end(), names_.begin(), names_.end());
  return c;
}

double Sampler::value(const std::string& name) const {
  for (std::size_t k = 0; k < names_.size(); ++k) {
    if (names_[k] == name) return values_[k];
  }
  throw std::out_of_range("sampler: no observable '" + name + "'");
}

void Sampler::measure(const Snapshot& s, const Accumulators& window, const SampleContext& ctx) {
  measure(one_piece(s), window, ctx);
}

void Sampler::measure(const SnapshotPieces& each, const Accumulators& window,
                      const SampleContext& ctx) {
  // The snapshot's scalars, the spins' sum (rough spheres) and the species' sums (mixtures)
  // along the kinetic temperature's pass.
  double L = 0, shear_rate = 0, offset = 0, inertia = 0, w2 = 0;
  std::size_t size = 0, spins = 0;
  std::fill(species_sum_.begin(), species_sum_.end(), 0.0);
  std::fill(species_count_.begin(), species_count_.end(), 0.0);
  const SnapshotPieces first_pass = [&](SnapshotVisitor f) {
    each([&](const Snapshot& s) {
      f(s);
      L = s.L;
      shear_rate = s.shear_rate;
      offset = s.offset;
      inertia = s.inertia;
      size += s.size();
      if (rough_) {
        for (const Vec3& w : s.omega) w2 += norm2(w);
        spins += s.omega.size();
      }
      if (!species_.empty()) {
        // T_S<k> = sum_{i in k} m_i |V_i|^2 / (3 N_k): peculiar velocities about the imposed
        // profile; the centre-of-mass velocity is zero in an engine's state, so none is
        // removed (the same definition as species_temperature() in engine/mixture_state.hpp).
        for (std::size_t i = 0; i < s.size() && s.species.size() == s.size(); ++i) {
          const auto it = std::lower_bound(species_.begin(), species_.end(), s.species[i]);
          if (it == species_.end() || *it != s.species[i]) continue;
          const auto q = static_cast<std::size_t>(it - species_.begin());
          const double m = s.mass.empty() ? 1.0 : s.mass[i];
          species_sum_[q] += m * norm2(s.peculiar(i));
          species_count_[q] += 1;
        }
      }
    });
  };
  const observables::KineticTemperature kt =
      observables::kinetic_temperature(first_pass, dimension_);
  const observables::LocalTemperatureResult lt = local_.measure(each);
  const auto& modes = modes_.measure(each);
  const observables::ModeSet& along_y = modes_y_.measure(each).front();
  profiles_.measure(each);
  const double volume = dimension_ == 2 ? L * L : L * L * L;  // area for disks
  const double n = static_cast<double>(size) / volume;
  const double dt = window.time;

  std::size_t k = 0;
  values_[k++] = kt.T;
  values_[k++] = lt.T;
  for (int c = 0; c < 6; ++c) values_[k++] = component(kt.tensor, c);
  Sym3 P;
  bool have_window = dt > 0;
  if (have_window) P = observables::pressure_tensor(window.kinetic, window.virial, volume, dt);
  for (int c = 0; c < 6; ++c) values_[k++] = have_window ? component(P, c) : kNaN;
  values_[k++] = have_window ? (P.trace() / dimension_) / (n * kt.T) : kNaN;
  // Collisions per particle per unit time (each collision involves two spheres), and energy
  // dissipated per particle per unit time.
  values_[k++] = have_window ? 2.0 * static_cast<double>(window.collisions) / (n_ * dt) : kNaN;
  values_[k++] = have_window ? window.energy_loss / (n_ * dt) : kNaN;
  values_[k++] = kt.momentum_lab.x;
  values_[k++] = kt.momentum_lab.y;
  values_[k++] = kt.momentum_lab.z;
  values_[k++] = kt.momentum_peculiar.x;
  values_[k++] = shear_rate;
  values_[k++] = ctx.alpha;
  values_[k++] = offset;
  for (int f = 0; f < observables::kNumModeFields; ++f) {
    for (const auto& set : modes) {
      const observables::ModeAmplitude& a = set.field[f];
      values_[k++] = a.re();
      values_[k++] = a.im();
      values_[k++] = a.amplitude();
      values_[k++] = a.phase();
      values_[k++] = a.floor;
    }
  }
  for (const observables::ModeAmplitude& a : along_y.field) {
    values_[k++] = a.re();
    values_[k++] = a.im();
    values_[k++] = a.amplitude();
    values_[k++] = a.phase();
    values_[k++] = a.floor;
  }
  if (rough_) {
    // T_rot = I sum |w|^2 / (3 N): three rotational degrees of freedom per grain, about zero
    // spin (the mean spin is not conserved, so none is subtracted).
    values_[k++] = spins == 0 ? kNaN : inertia * w2 / (3.0 * static_cast<double>(n_));
    values_[k++] = ctx.beta;
  }
  if (!species_.empty()) {
    for (std::size_t q = 0; q < species_.size(); ++q) {
      values_[k++] =
          species_count_[q] > 0 ? species_sum_[q] / (dimension_ * species_count_[q]) : kNaN;
    }
  }
}

}  // namespace granshear::simulation
