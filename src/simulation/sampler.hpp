#pragma once
// One sample of a run: every observable of docs/observables.md from a synchronized snapshot and the
// engine's running sums since the previous sample (the window). The same values go to
// timeseries.csv, the H5MD observables and the progress line; columns() names them.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/snapshot.hpp"
#include "engine/accumulators.hpp"
#include "observables/fourier_modes.hpp"
#include "observables/local_temperature.hpp"
#include "observables/profiles.hpp"

namespace granshear::simulation {

struct SampleContext {
  int stage = 0;
  double alpha = 1;
  std::uint64_t events = 0;  // all engine events so far (collisions, stale, crossings, rebuilds)
  double beta = std::numeric_limits<double>::quiet_NaN();  // rough spheres: tangential restitution
};

class Sampler {
 public:
  // rough: rough spheres (snapshots carry spins): the columns T_rot and beta follow the others.
  // dimension 2 (hard disks, docs/two-dimensions.md): T with 2 degrees of freedom, the pressure
  // tensor per area, Z = (P_xx + P_yy) / (2 n T), and the mode_* columns along y (there is no z).
  // species (mixtures, docs/mixtures.md): the distinct species labels (>= 0, ascending) of the
  // grains; a column T_S<k> per label follows the others: sum_{i in k} m_i |V_i|^2 / (3 N_k).
  // Empty (identical grains, a continuous size distribution): no such columns. The other
  // columns of a mixture are mass-weighted (the observables take Snapshot::mass).
  Sampler(std::size_t n_particles, int profile_bins, int local_flow_bins, std::vector<int> modes,
          bool rough = false, int dimension = 3, std::vector<std::int32_t> species = {});

  // Column names of timeseries.csv: collisions, events, time, stage, then values().
  std::vector<std::string> columns() const;
  // Names of the double-valued columns (after collisions, events, time, stage).
  const std::vector<std::string>& value_names() const { return names_; }

  // Measure. `window` = accumulators now minus at the previous sample; a window of zero length
  // gives NaN for the windowed quantities (pressure tensor, collision and dissipation rates).
  void measure(const Snapshot& s, const Accumulators& window, const SampleContext& ctx);
  // The same from a snapshot in pieces (the same values bit for bit, without the whole snapshot).
  void measure(const SnapshotPieces& each, const Accumulators& window, const SampleContext& ctx);

  const std::vector<double>& values() const { return values_; }
  double value(const std::string& name) const;
  double temperature() const { return values_[0]; }
  const observables::Profile& profile_y() const { return profiles_.along_y(); }
  const observables::Profile& profile_z() const { return profiles_.along_z(); }
  const std::vector<observables::ModeSet>& modes() const { return modes_.modes(); }
  // The m = 1 modes along y (k = (0, 2 pi / L, 0)): columns mode_<field>_y_*.
  const observables::ModeSet& mode_y() const { return modes_y_.modes().front(); }

 private:
  std::size_t n_;
  bool rough_ = false;
  int dimension_ = 3;
  std::vector<std::int32_t> species_;
  std::vector<double> species_sum_, species_count_;  // scratch per label
  std::vector<std::string> names_;
  std::vector<double> values_;
  observables::LocalFlowTemperature local_;
  observables::FourierModes modes_;
  observables::FourierModes modes_y_{{1}, observables::ModeAxis::y};
  observables::Profiles profiles_;
};

}  // namespace granshear::simulation
