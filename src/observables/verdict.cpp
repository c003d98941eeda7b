#include "observables/verdict.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "observables/running_stats.hpp"

namespace granshear::observables {

namespace {

struct Exceed {
  double fraction = 0, max = 0, rms = 0;
  std::size_t n = 0, above = 0;
};

Exceed exceed(std::span<const double> x, double threshold) {
  Exceed e;
  e.n = x.size();
  if (x.empty()) return e;
  std::size_t above = 0;
  double sq = 0, mx = -std::numeric_limits<double>::infinity();
  for (double v : x) {
    if (v > threshold) ++above;
    sq += v * v;
    mx = std::max(mx, v);
  }
  e.above = above;
  e.fraction = static_cast<double>(above) / static_cast<double>(x.size());
  e.max = mx;
  e.rms = std::sqrt(sq / static_cast<double>(x.size()));
  return e;
}

}  // namespace

StabilityVerdict stability_verdict(const VerdictInput& in) {
  if (in.N == 0) throw std::invalid_argument("stability_verdict: N must be positive");
  if (in.dimension != 2 && in.dimension != 3)
    throw std::invalid_argument("stability_verdict: dimension must be 2 or 3");
  const double d = static_cast<double>(in.dimension);
  StabilityVerdict v;
  v.N = in.N;
  const double sqrtN = std::sqrt(static_cast<double>(in.N));
  const double fs = kSustainedFraction;

  RunningStats T;
  for (double x : in.T) T.add(x);
  v.T_samples = T.count();
  v.T_mean = T.mean();
  v.T_relative_std = T.count() >= 2 ? T.relative_stddev() : 0.0;
  v.T_relative_std_bound = std::max(
      kTRelStdMin, kTRelStdNoiseMultiple * std::sqrt(2.0 / (d * static_cast<double>(in.N))));
  v.unsteady_T = T.count() >= 2 && v.T_relative_std > v.T_relative_std_bound;

  v.ux_floor = 2.0 / sqrtN;
  const Exceed ux = exceed(in.ux_thermal, kUxThermalThreshold);
  v.ux_samples = ux.n;
  v.ux_fraction_above = ux.fraction;
  v.ux_max = ux.max;
  v.ux_rms = ux.rms;
  v.flow_structure = ux.n > 0 && ux.fraction >= fs;

  v.density_floor = 2.0 / sqrtN;
  v.density_threshold = kModeFloorMultiple * v.density_floor;
  const Exceed dn = exceed(in.density, v.density_threshold);
  v.density_samples = dn.n;
  v.density_fraction_above = dn.fraction;
  v.density_max = dn.max;
  v.density_structure = dn.n > 0 && dn.fraction >= fs;

  v.temperature_floor = 2.0 * std::sqrt(2.0 / d) / sqrtN;
  v.temperature_threshold = kModeFloorMultiple * v.temperature_floor;
  const Exceed tm = exceed(in.temperature, v.temperature_threshold);
  v.temperature_samples = tm.n;
  v.temperature_fraction_above = tm.fraction;
  v.temperature_max = tm.max;
  v.temperature_structure = tm.n > 0 && tm.fraction >= fs;

  const bool coupled = v.density_structure || v.temperature_structure || v.unsteady_T;
  v.unstable = v.flow_structure && coupled;

  // The counts behind each fraction, and the count the fraction must reach, so that a
  // borderline case reads unambiguously (9.95 % is not 10 %).
  auto counted = [&](const Exceed& e) {
    return fmt::format("{} of {} samples = {:.6g}%, need >= {:.6g}% = {:.6g} samples", e.above, e.n,
                       100 * e.fraction, 100 * fs, fs * static_cast<double>(e.n));
  };
  v.reason = fmt::format(
      "{}: flow {} (|ux|/sqrt(T) > {:.6g} in {}); density mode {} (above {:.6g} floors in {}); "
      "temperature mode {} (above {:.6g} floors in {}); T rel. std {:.6g} {} bound {:.6g} ({})",
      v.verdict(), v.flow_structure ? "yes" : "no", kUxThermalThreshold, counted(ux),
      v.density_structure ? "yes" : "no", kModeFloorMultiple, counted(dn),
      v.temperature_structure ? "yes" : "no", kModeFloorMultiple, counted(tm), v.T_relative_std,
      v.unsteady_T ? ">" : "<=", v.T_relative_std_bound, v.unsteady_T ? "unsteady" : "steady");
  return v;
}

std::string_view stability_rule_text() {
  return "A run is unstable when (1) the u_x Fourier mode at k = 2 pi / L exceeds 0.5 thermal "
         "velocities (|u_x,k| > 0.5 sqrt(T)) in at least 10 % of the production samples -- twice "
         "the level to which uniform shear amplifies thermal noise in the stable runs, so "
         "amplified noise alone does not pass -- and (2) the coupled density / temperature branch "
         "shows it too: the density mode or the temperature mode exceeds 10 times its "
         "N-particle noise floor in at least 10 % of the samples, or the temperature's relative "
         "standard deviation over the window exceeds max(0.05, 5 sqrt(2 / (3 N))). Otherwise it "
         "is stable. The same thresholds apply to every run.";
}

}  // namespace granshear::observables
