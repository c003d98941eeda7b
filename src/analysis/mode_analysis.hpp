#pragma once
// Mode-by-mode comparison of a run's hydrodynamic fluctuations with the linear theory (issue 9;
// docs/modes.md).
//
// Input: the Fourier amplitudes A_f(k_m), f = n, T, u_x, u_y, u_z, of one stage of a run
// (timeseries.csv; observables/fourier_modes.hpp for the normalisation: relative density,
// absolute temperature and velocities, coefficient of exp(-i k z)).
//
// 1. Uniform time grid. Correlations need equal spacing in time. A run sampled with
//    [output] every_time = dt is used as it is (the stage-start and stage-end samples, which are
//    off the grid, are dropped); a run sampled by collisions is interpolated linearly onto a grid
//    with the median spacing (said so in the output).
// 2. Stationary window [start, end): unless given, start = the first sample at which the
//    temperature, smoothed by a centred moving average over max(5, n/100) samples, enters the band
//    mean +- 3 sd of the smoothed temperature over the last half of the stage (the reference);
//    end = the end of the stage. Stationarity is tested, not assumed: the relative standard
//    deviation of T must stay below max(0.05, 5 sqrt(2 / (3 N))) (the verdict's UNSTEADY_T
//    threshold) and the means of the two halves of the window must agree within 4 combined
//    blocking standard errors.
// 3. Theory state: the run's density and alpha, the mean temperature of the window and the run's
//    own (imposed) shear rate a: LinearizedHydrodynamics(n, T, alpha, a). Uniform shear flow is
//    non-Newtonian, so a run at the Navier-Stokes energy-balance rate settles below the theory's
//    steady temperature: this state is then not steady in the theory; its heating_imbalance
//    (2 eta a^2 / (3 n) - zeta0 T) is reported with the theory's steady temperature for the run's
//    a, and the eigenvalues are also given at the energy-balance state at the measured T (shear
//    rate a_eb(T)).
// 4. Per k_m: C(t) = <A(t) A(0)^dagger> over the window (observables/time_correlation.hpp, 5 x 5,
//    blocked error bars), against the theory's G(t) C(0) (theory/mode_correlation.hpp) with the
//    error of C(0) propagated, and against G(t - t0) C(t0) (t0 = 3 mean free times: anchored
//    after the kinetic, non-hydrodynamic decay); per branch a fit against the eigenvalue, with
//    delete-one-block jackknife errors over 20 blocks of time origins:
//      shear_y  C_{uy,uy}: exponential, rate against nu k^2 (shear_x likewise with C_{ux,ux}
//               when a = 0; under shear C_{ux,ux} is not an exponential);
//      sound    C_{uz,uz}: damped oscillation (conjugate pair), against the sound pair;
//      heat, sound+, sound-  the amplitudes projected on the theory's left eigenvectors of the
//               (n, T, u_z) block, each autocorrelation fitted by one complex exponential.
//    Fits start after 3 mean free times (Enskog collision frequency) to skip the kinetic
//    short-time part, and extend over 1.5 decay times of the branch (3 for the oscillating
//    pair), capped by the window (each jackknife block must be longer than the longest lag).
//    Measured generators: K = log(C(t0 + t) C(t0)^-1) / t for the shear block (u_x, u_y) and the
//    longitudinal block (n, T, u_z), i.e. the linear operator the data obey (exact for a linear
//    Markov process, for any C), element by element against M_sim, with its eigenvalues against
//    the theory's. For the shear block K_xy is the lift-up coupling (theory -a) and K_yx the
//    feedback of u_x on u_y (theory 0).
//    Lift-up response: R(t) = [C_xy(t) - C_xy(0) C_yy(t) / C_yy(0)] / C_yy(t), the part of the
//    u_x - u_y cross-correlation generated since t = 0, which the theory's Jordan block makes
//    exactly -a t whatever the decay rate; its slope through the origin over [t0, 1/(nu k^2)].
// 5. Growth (all samples of the stage): per k_m and field the departure from the noise floor and
//    the exponential growth rate between departure and saturation (observables/mode_growth.hpp,
//    applied to the first growth episode: up to where the 5-sample smoothed amplitude falls below
//    half its running maximum),
//    next to the theory's largest Re lambda of the branch the field belongs to, at the mean
//    temperature of the fitted window, and the transient (lift-up and largest) gains.
#include <complex>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "observables/mode_growth.hpp"
#include "observables/time_correlation.hpp"

namespace granshear::analysis {

inline constexpr int kModeFieldCount = 5;  // n, T, ux, uy, uz (observables::ModeField order)
const char* mode_field_label(int f);       // "n", "T", "ux", "uy", "uz"

// One stage of a run: the raw samples (time need not be uniform).
struct ModeSeries {
  std::string name;
  std::size_t N = 0;
  double box = 0, density = 0, alpha = 1, shear_rate = 0;
  int stage = 0;
  std::string stage_name;
  std::vector<double> time, collisions, T;
  std::vector<int> m;
  // Per mode number (index as m): amplitude[j][i * 5 + f], floor[j][i * 5 + f].
  std::vector<std::vector<std::complex<double>>> amplitude;
  std::vector<std::vector<double>> floor;
  std::size_t samples() const { return time.size(); }
};

// The stage `stage` (-1: the last) of a run directory: timeseries.csv, and N, box from
// summary.json (or config.toml while the run is still going). Throws std::runtime_error with a
// message naming the file on anything missing.
ModeSeries read_mode_series(const std::filesystem::path& run_dir, int stage = -1);

struct ModeAnalysisOptions {
  std::vector<int> m;                  // empty: every mode of the series
  std::optional<double> window_start;  // absolute times; default: chosen (see above)
  std::optional<double> window_end;
  std::size_t jackknife_blocks = 20;
  bool correlations = true;  // false: growth only (cheap)
};

struct WindowChoice {
  bool ok = false;
  std::size_t first = 0, last = 0;  // indices of the uniform grid, [first, last)
  double t_start = 0, t_end = 0, length = 0;
  std::string how;
  double T_mean = 0, T_error = 0, T_relative_std = 0;
  double T_reference = 0, T_band = 0;  // reference mean and band half-width of the smoothed T
  std::size_t smoothing_samples = 0;   // width of the moving average of T
  bool stationary = false;
  std::string stationarity;  // the tests and their numbers
};

struct TheoryState {
  bool ok = false;
  std::string error;
  std::string state;              // the states the theory is evaluated at, in words
  double T = 0;                   // temperature the theory is evaluated at (window mean)
  double shear_rate = 0;          // the run's (imposed) a
  double shear_rate_balance = 0;  // Navier-Stokes energy-balance a at T (theory steady state)
  double T_balance = 0;           // theory's steady T for the run's a (NaN at alpha = 1)
  double heating_imbalance = 0;   // 2 eta a^2 / (3 n) - zeta0 T at (n, T, alpha, a)
  double heating_imbalance_relative = 0;  // / (zeta0 T); NaN at alpha = 1
  double nu = 0;                          // eta / n at T
  double collision_frequency = 0;         // Enskog, per particle: 4 sqrt(pi) n chi sqrt(T)
  double lag_first = 0;                   // 3 / collision_frequency
};

// Measured against theory for one branch. Rates and frequencies in the SIMULATION convention:
// the fitted amplitude behaves as exp((-gamma + i omega) t); the theory's eigenvalue lambda then
// corresponds to gamma = -Re lambda, omega = -Im lambda (|Im lambda| for the pair model).
struct BranchFit {
  std::string branch;  // shear_y, shear_x, sound, heat, sound+, sound-
  std::string method;
  std::complex<double> eigenvalue;          // theory lambda (exp(+ikz) convention), run state
  std::complex<double> eigenvalue_balance;  // at the energy-balance state at the same T
  double theory_gamma = 0, theory_omega = 0;
  bool resolved = true;
  bool ok = false;
  std::string note;
  double gamma = 0, gamma_error = 0, omega = 0, omega_error = 0;
  double lag_first = 0, lag_last = 0;
  double chi2_reduced = 0;
};

// K = log(C(t0 + t) C(t0)^-1) / t on a block of fields (simulation convention: dA/dt = K A).
struct GeneratorEstimate {
  bool ok = false;
  std::string block;        // "shear" (ux, uy) or "longitudinal" (n, T, uz)
  std::vector<int> fields;  // indices into (n, T, ux, uy, uz)
  double t0 = 0, t = 0;
  std::vector<std::complex<double>> K, K_theory;  // row-major d x d; theory: M_sim block
  std::vector<double> K_err_re, K_err_im;         // jackknife
  std::vector<std::complex<double>> eigenvalues, eigenvalues_theory;
  std::vector<double> eig_err_re, eig_err_im;
  std::vector<std::string> eigen_label;  // branch of the matched theory eigenvalue
  std::string note;
};

// R(t) of the shear block (see above): measured with jackknife errors, theory -a t.
struct LiftUpResponse {
  bool ok = false;
  std::vector<double> t, R, R_error;
  double slope = 0, slope_error = 0, slope_theory = 0;  // fitted over [fit_first, fit_last]
  double fit_first = 0, fit_last = 0;
  std::string note;
};

struct GrowthComparison {
  int m = 1;
  std::string field;
  std::optional<std::size_t> departure;  // sample index in the stage
  double departure_time = 0, departure_collisions = 0;
  observables::GrowthFit fit;
  double fit_t_first = 0, fit_t_last = 0;  // times of the fitted window's first and last samples
  // Plateau split (fit.split): where the rise levelled off and where growth resumed; the
  // fitted window of the later growth (fit.after_ok).
  double plateau_time = 0, growth_resumes_time = 0;
  double after_t_first = 0, after_t_last = 0;
  double episode_end_time = 0;  // end of the first growth episode (the series the fit sees)
  double T_fit = 0;  // theory T: mean over the fitted window, else around the departure, else
                     // the stationary window's
  std::string theory_branch;                       // the branch carrying the field
  std::complex<double> theory_eigenvalue;          // largest Re of that branch block, run state
  std::complex<double> theory_eigenvalue_balance;  // same at the energy-balance state
  double lift_up_gain = 0, lift_up_time = 0;       // u_y -> u_x at k_m (thermal units)
  bool gain_bounded = true;
  double max_gain = 0, time_of_max = 0;
};

struct ElementAgreement {
  int a = 0, b = 0;
  bool imaginary = false;  // the symmetry-allowed part (imaginary iff exactly one of a, b is u_z)
  double rms_z = 0;        // rms of (measured - theory) / combined error over the fitted lags
  double forbidden_rms_z = 0;  // the other part against zero (z -> -z symmetry: should be ~1)
  std::size_t lags = 0;
};

struct ModeResult {
  int m = 1;
  double k = 0;
  bool correlations = false;
  std::string correlation_note;
  observables::TimeCorrelation C;                       // 5 x 5 over the window
  std::vector<std::complex<double>> predicted;          // G(t) C(0), layout of C.value
  std::vector<double> predicted_error;                  // |.| propagated from C(0)
  std::vector<std::complex<double>> predicted_balance;  // G(t) C(0) at the energy-balance state
  std::vector<ElementAgreement> agreement;              // 25 elements, run state
  std::vector<ElementAgreement> agreement_balance;      // 25 elements, energy-balance state
  // Theory at k_m (run state; and energy-balance state at the same T).
  std::vector<std::pair<std::string, std::complex<double>>> spectrum, spectrum_balance;
  double lift_up_gain = 0, lift_up_time = 0, max_gain = 0, time_of_max = 0;
  bool gain_bounded = true;
  double projector_condition = 0;
  std::vector<BranchFit> branches;
  GeneratorEstimate shear_generator, longitudinal_generator;
  LiftUpResponse lift_up;
  // G(t - t0) C(t0) for lags >= t0 (layout of C.value; zero below t0).
  std::vector<std::complex<double>> predicted_t0;
  std::vector<GrowthComparison> growth;  // one per field
};

struct ModeAnalysis {
  std::string name;
  std::filesystem::path dir;
  std::size_t N = 0;
  double box = 0, density = 0, alpha = 1, shear_rate = 0;
  int stage = 0;
  std::string stage_name;
  std::size_t samples = 0, grid_samples = 0;
  double dt = 0;
  bool resampled = false;
  std::string sampling;
  WindowChoice window;
  TheoryState theory;
  std::vector<ModeResult> modes;
  // The first (m, field) to leave its noise floor (earliest departure; ties: lower m, then the
  // order n, T, ux, uy, uz), as indices into modes[].growth.
  std::optional<std::pair<std::size_t, std::size_t>> first_departure;
  std::vector<std::string> notes;
  // The raw series of the stage (for the plots): time, T, |A| and floors per analysed m.
  std::vector<double> series_time, series_T;
  std::vector<std::vector<double>> series_amp, series_floor;  // [q][i * 5 + f]
};

// Throws std::invalid_argument for a requested m that the series does not hold, or a series too
// short to analyse (fewer than 16 samples).
ModeAnalysis analyse_modes(const ModeSeries& series, const ModeAnalysisOptions& options = {});
ModeAnalysis analyse_modes(const std::filesystem::path& run_dir,
                           const ModeAnalysisOptions& options = {});

// modes.json: everything, including the correlation matrices (for the plots and the report,
// python/granshear/modes_plots.py and modes_report.py).
nlohmann::ordered_json to_json(const ModeAnalysis& a);

// For `granshear reproduce`: a compact block per run (window, theory state, first departure with
// its measured rate next to the theory's eigenvalue and transient gain, every departure, and the
// branch fits). Analyses the run directory itself; never throws: {"error": "..."} on failure.
nlohmann::ordered_json reproduce_modes_block(const std::filesystem::path& run_dir);
nlohmann::ordered_json modes_summary_json(const ModeAnalysis& a);

}  // namespace granshear::analysis
