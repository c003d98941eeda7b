#pragma once
// What a finished run says about stability, with the same rule for every run (reproduction and
// sweeps): steady temperature and its fluctuation, the largest u_x structure in thermal units, the
// mode that leaves its noise floor first and its measured growth rate, the stability verdict, and
// the linear theory's prediction for the same density, alpha and box.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "observables/mode_growth.hpp"
#include "observables/verdict.hpp"

namespace granshear::analysis {

struct RunAnalysis {
  std::string name;
  std::filesystem::path dir;
  std::size_t N = 0;
  int dimension = 3;  // summary.json's dimension (2: hard disks; modes along y)
  double alpha = 1, density = 0, box = 0, shear_rate = 0;
  std::size_t samples = 0;  // production samples
  double production_collisions = 0, production_time = 0;
  double initial_temperature = 0;           // at the start of the production stage
  double T_mean = 0, T_relative_std = 0;    // after the transient (summary window)
  double max_mode_ux = 0;                   // max |u_x(k1)| / sqrt(T) over the production
  std::optional<std::string> growing_mode;  // first of ux, n, T, uz to leave its floor
  std::optional<double> departure_collisions, departure_time;
  observables::GrowthFit growth;  // of the growing mode
  observables::StabilityVerdict verdict;
  // Linear theory (Enskog, Navier-Stokes) for this density, alpha and N.
  double k_c = 0, N_c = 0, alpha_c = 0, theory_shear_rate_T1 = 0;
  double predicted_growth_rate_T1 = 0;  // largest Re(lambda) at k = 2 pi / L, state at T = 1
  double predicted_growth_rate = 0;     // the same at the run's mean temperature (x sqrt(T))
};

// Analyse the last stage of a run directory (timeseries.csv, config.toml, summary.json).
RunAnalysis analyse_run(const std::filesystem::path& dir, const std::string& name = "");

nlohmann::ordered_json to_json(const RunAnalysis& a);

}  // namespace granshear::analysis
