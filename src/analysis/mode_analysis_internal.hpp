#pragma once
// The pieces of the mode analysis (mode_analysis.hpp), shared by its source files and by nothing
// else:
//   mode_analysis_series.cpp       reading a run directory;
//   mode_analysis_window.cpp       the uniform time grid and the stationary window (steps 1, 2);
//   mode_analysis.cpp              the theory state and the driver (steps 3 to 5);
//   mode_analysis_correlation.cpp  correlation matrices against the theory (step 4);
//   mode_analysis_fit.cpp          branch fits, measured generators, lift-up response (step 4);
//   mode_analysis_growth.cpp       growth of every field against the theory (step 5);
//   mode_analysis_json.cpp         modes.json and the reproduction's modes block.
#include <complex>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/mode_analysis.hpp"
#include "observables/time_correlation.hpp"
#include "theory/linear_operator.hpp"
#include "theory/spectrum.hpp"

namespace granshear::analysis::detail {

namespace th = granshear::theory;
namespace ob = granshear::observables;
using cd = std::complex<double>;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr int NF = kModeFieldCount;
inline constexpr int F_N = 0, F_T = 1, F_UX = 2, F_UY = 3, F_UZ = 4;
inline constexpr const char* kFieldNames[NF] = {"n", "T", "ux", "uy", "uz"};

// Fit ranges: in units of the branch's decay time, and the cap on the number of lags.
inline constexpr double kDecayTimesFitted = 3.0;  // lags of the correlation matrix
inline constexpr double kExpDecayTimes = 1.5;     // exponential fits
inline constexpr double kPairDecayTimes = 3.0;    // damped-oscillation fits
inline constexpr double kMeanFreeTimesSkipped = 3.0;
inline constexpr std::size_t kMaxLags = 400;
inline constexpr std::size_t kMinFitPoints = 6;

// Numbers in the analysis's explanatory texts (printf-style %g precision; "–" if not finite).
std::string text_g(double x, int precision = 4);
std::string text_f(double x, int decimals);

double mean_of(const std::vector<double>& v, std::size_t a, std::size_t b);

// The stage on a uniform time grid (step 1).
struct Grid {
  std::vector<double> t, T;
  std::vector<std::vector<cd>> A;  // per selected m: [i * 5 + f]
  double dt = 0;
  bool resampled = false;
  std::string how;
};
// mj: indices into s.m of the modes analysed.
Grid uniform_grid(const ModeSeries& s, const std::vector<std::size_t>& mj);
WindowChoice choose_window(const Grid& g, std::size_t N, const ModeAnalysisOptions& opt);

th::LinearizedHydrodynamics make_op(double n, double T, double alpha, double a);
// The Navier-Stokes energy-balance state at T (equilibrium at alpha = 1).
th::LinearizedHydrodynamics make_balance_op(double n, double T, double alpha);
// Largest-real-part eigenvalue of the longitudinal block (n, T, u_z), with its branch.
std::pair<th::Branch, cd> leading_longitudinal(const th::Spectrum& s);
std::string branch_label(th::Branch b);

// A branch the sampling resolves: decaying, decay time >= 2 dt, period >= 4 dt.
bool resolved_by_sampling(cd lambda, double dt);

// Components `fields` of the samples A[i * 5 + f], i < rows.
std::vector<cd> components(const std::vector<cd>& A, std::size_t rows,
                           const std::vector<int>& fields);

// What the correlation work of one mode at k needs: its samples on the grid, the window, the
// theory at the run state (op, sp) and at the energy-balance state (opb, spb).
struct ModeContext {
  const std::vector<cd>& A;
  std::size_t rows;
  const WindowChoice& window;
  std::size_t blocks;  // jackknife blocks
  double dt;
  double k;
  double shear_rate;
  const TheoryState& theory;
  const th::LinearizedHydrodynamics& op;
  const th::LinearizedHydrodynamics& opb;
  const th::Spectrum& sp;
  const th::Spectrum& spb;
};

// The number of lags (0 .. n-1) the correlation matrix gets: 3 decay times of the slowest
// resolved branch, capped by the window (jackknife blocks longer than the longest lag) and
// kMaxLags. Explains unresolved branches and caps in `note`; 0 if the window is too short.
std::size_t correlation_lag_count(const ModeContext& c, std::string& note);

// C(t) over the window, G(t) C(0) at both states with the error of C(0) propagated, and the
// agreement per element from the first fitted lag on.
void correlate_with_theory(const ModeContext& c, std::size_t lags, std::size_t lag_first,
                           ModeResult& mr);
// G(t - t0) C(t0) for lags >= t0 = lag_first.
void anchored_prediction(const ModeContext& c, std::size_t lag_first, ModeResult& mr);

// Step 4's fits: shear, sound and the longitudinal projections; the measured generators of
// both blocks and the lift-up response. mr.C must be set.
void fit_branches(const ModeContext& c, std::size_t lag_first, ModeResult& mr);
void measure_generators(const ModeContext& c, std::size_t lag_first, ModeResult& mr);

// Step 5 for field f of the mode s.m[j] (wavenumber k), over all samples of the stage: departure,
// growth fit, and the theory at the temperature of the growth (if theory_ok). T_window: the
// theory state's T, used when the field never departs.
GrowthComparison compare_growth(const ModeSeries& s, std::size_t j, int f, double k,
                                double T_window, bool theory_ok);

}  // namespace granshear::analysis::detail
