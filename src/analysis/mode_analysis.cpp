#include "analysis/mode_analysis.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "io/config.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "observables/blocking.hpp"
#include "observables/decay_fit.hpp"
#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/mode_correlation.hpp"
#include "theory/propagator.hpp"
#include "theory/spectrum.hpp"
#include "theory/uniform_shear.hpp"

namespace granshear::analysis {

namespace {

namespace fs = std::filesystem;
namespace th = granshear::theory;
namespace ob = granshear::observables;
using cd = std::complex<double>;
using json = nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int NF = kModeFieldCount;
constexpr int F_N = 0, F_T = 1, F_UX = 2, F_UY = 3, F_UZ = 4;
const char* const kFieldNames[NF] = {"n", "T", "ux", "uy", "uz"};

// Fit ranges: in units of the branch's decay time, and the cap on the number of lags.
constexpr double kDecayTimesFitted = 3.0;  // lags of the correlation matrix
constexpr double kExpDecayTimes = 1.5;     // exponential fits
constexpr double kPairDecayTimes = 3.0;    // damped-oscillation fits
constexpr double kMeanFreeTimesSkipped = 3.0;
constexpr std::size_t kMaxLags = 400;
constexpr std::size_t kMinFitPoints = 6;

json num(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

std::string pm(double x, double e, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "–";
  return fmt(x, spec) + " ± " + fmt(e, "%.2g");
}

double mean_of(const std::vector<double>& v, std::size_t a, std::size_t b) {
  if (b <= a) return kNaN;
  double s = 0;
  for (std::size_t i = a; i < b; ++i) s += v[i];
  return s / static_cast<double>(b - a);
}

// ---------------------------------------------------------------------------------------------
// Uniform time grid.

struct Grid {
  std::vector<double> t, T;
  std::vector<std::vector<cd>> A;  // per selected m: [i * 5 + f]
  double dt = 0;
  bool resampled = false;
  std::string how;
};

Grid uniform_grid(const ModeSeries& s, const std::vector<std::size_t>& mj) {
  const std::size_t n = s.samples();
  Grid g;
  std::vector<double> d;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double x = s.time[i + 1] - s.time[i];
    if (x > 0) d.push_back(x);
  }
  if (d.size() < 8)
    throw std::invalid_argument("mode analysis: fewer than 8 distinct sample times");
  std::vector<double> ds = d;
  std::nth_element(ds.begin(), ds.begin() + static_cast<std::ptrdiff_t>(ds.size() / 2), ds.end());
  const double dt = ds[ds.size() / 2];
  const double tol = 1e-6 * dt;
  // Longest run of consecutive samples spaced by dt.
  std::size_t best_a = 0, best_len = 1, a = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const bool on = std::abs((s.time[i + 1] - s.time[i]) - dt) <= tol;
    if (!on) a = i + 1;
    const std::size_t len = i + 2 - a;
    if (on && len > best_len) best_len = len, best_a = a;
  }
  g.dt = dt;
  g.A.resize(mj.size());
  if (static_cast<double>(best_len) >= 0.9 * static_cast<double>(n) - 3) {
    for (std::size_t i = best_a; i < best_a + best_len; ++i) {
      g.t.push_back(s.time[i]);
      g.T.push_back(s.T[i]);
      for (std::size_t j = 0; j < mj.size(); ++j) {
        for (int f = 0; f < NF; ++f) g.A[j].push_back(s.amplitude[mj[j]][i * NF + f]);
      }
    }
    std::ostringstream o;
    o << "sampled by time every dt = " << fmt(dt, "%.6g") << " (" << best_len << " of " << n
      << " samples on the grid; samples off it, at stage start or end, dropped)";
    g.how = o.str();
    return g;
  }
  // Sampled by collisions (spacing varies with the collision rate): linear interpolation.
  double dmin = *std::min_element(d.begin(), d.end()), dmax = *std::max_element(d.begin(), d.end());
  const double t0 = s.time.front(), t1 = s.time.back();
  const auto ng = static_cast<std::size_t>(std::floor((t1 - t0) / dt + 1e-9)) + 1;
  std::size_t r = 0;
  for (std::size_t q = 0; q < ng; ++q) {
    const double tq = t0 + static_cast<double>(q) * dt;
    while (r + 2 < n && s.time[r + 1] <= tq) ++r;
    const double span = s.time[r + 1] - s.time[r];
    const double w = span > 0 ? std::clamp((tq - s.time[r]) / span, 0.0, 1.0) : 1.0;
    g.t.push_back(tq);
    g.T.push_back((1 - w) * s.T[r] + w * s.T[r + 1]);
    for (std::size_t j = 0; j < mj.size(); ++j) {
      for (int f = 0; f < NF; ++f) {
        g.A[j].push_back((1 - w) * s.amplitude[mj[j]][r * NF + f] +
                         w * s.amplitude[mj[j]][(r + 1) * NF + f]);
      }
    }
  }
  g.resampled = true;
  std::ostringstream o;
  o << "not sampled by time (spacing " << fmt(dmin) << " to " << fmt(dmax)
    << "; sampled by collisions?): interpolated linearly onto a uniform grid dt = " << fmt(dt)
    << " (the median spacing), " << ng << " points. Interpolation smooths fluctuations faster "
    << "than dt; use [output] every_time for correlation work.";
  g.how = o.str();
  return g;
}

// ---------------------------------------------------------------------------------------------
// Stationary window.

WindowChoice choose_window(const Grid& g, std::size_t N, const ModeAnalysisOptions& opt) {
  WindowChoice w;
  const std::size_t n = g.t.size();
  w.smoothing = std::max<std::size_t>(5, n / 100) | 1u;  // odd
  // Centred moving average (truncated at the ends).
  std::vector<double> pre(n + 1, 0.0), Ts(n);
  for (std::size_t i = 0; i < n; ++i) pre[i + 1] = pre[i] + g.T[i];
  const std::size_t h = w.smoothing / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= h ? i - h : 0, b = std::min(n, i + h + 1);
    Ts[i] = (pre[b] - pre[a]) / static_cast<double>(b - a);
  }
  const std::size_t ref0 = n / 2;
  w.T_reference = mean_of(Ts, ref0, n);
  double var = 0;
  for (std::size_t i = ref0; i < n; ++i) var += (Ts[i] - w.T_reference) * (Ts[i] - w.T_reference);
  var /= static_cast<double>(std::max<std::size_t>(1, n - ref0 - 1));
  // 3 sd of the smoothed T, at least 0.2 % of T (an elastic run conserves T to rounding).
  w.T_band = std::max(3.0 * std::sqrt(var), 0.002 * std::abs(w.T_reference));
  std::ostringstream how;
  std::size_t first = 0, last = n;
  if (opt.window_start) {
    first = static_cast<std::size_t>(
        std::lower_bound(g.t.begin(), g.t.end(), *opt.window_start - 1e-9 * g.dt) - g.t.begin());
    how << "start given (t >= " << fmt(*opt.window_start, "%.6g") << ")";
  } else {
    first = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(Ts[i] - w.T_reference) <= w.T_band) {
        first = i;
        break;
      }
    }
    how << "start: first sample where T, smoothed over " << w.smoothing
        << " samples, enters the band " << fmt(w.T_reference) << " ± " << fmt(w.T_band)
        << " (mean ± max(3 sd, 0.2 %) of the smoothed T over the last half of the stage)";
  }
  if (opt.window_end) {
    last = static_cast<std::size_t>(
        std::upper_bound(g.t.begin(), g.t.end(), *opt.window_end + 1e-9 * g.dt) - g.t.begin());
    how << "; end given (t <= " << fmt(*opt.window_end, "%.6g") << ")";
  } else {
    how << "; end: the end of the stage";
  }
  w.how = how.str();
  if (first >= last || last - first < 16) {
    w.ok = false;
    w.first = std::min(first, n);
    w.last = std::max(w.first, std::min(last, n));
    w.stationarity = "window shorter than 16 samples";
    return w;
  }
  w.ok = true;
  w.first = first;
  w.last = last;
  w.t_start = g.t[first];
  w.t_end = g.t[last - 1];
  w.length = w.t_end - w.t_start + g.dt;
  const std::vector<double> Tw(g.T.begin() + static_cast<std::ptrdiff_t>(first),
                               g.T.begin() + static_cast<std::ptrdiff_t>(last));
  const ob::BlockingResult b = ob::block_average(Tw);
  w.T_mean = b.mean;
  w.T_error = b.std_error;
  w.T_relative_std = b.relative_stddev;
  const double thr = std::max(0.05, 5.0 * std::sqrt(2.0 / (3.0 * static_cast<double>(N))));
  const std::size_t half = Tw.size() / 2;
  const ob::BlockingResult b1 = ob::block_average(std::span<const double>(Tw.data(), half));
  const ob::BlockingResult b2 =
      ob::block_average(std::span<const double>(Tw.data() + half, Tw.size() - half));
  const double se = std::hypot(b1.std_error, b2.std_error);
  const double diff = std::abs(b1.mean - b2.mean);
  const double drift = se > 0 ? diff / se : 0.0;
  const bool steady = w.T_relative_std <= thr;
  // A drift must be significant (4 standard errors) and matter (0.5 % of T).
  const bool no_drift = drift <= 4.0 || diff <= 0.005 * std::abs(w.T_mean);
  w.stationary = steady && no_drift;
  std::ostringstream st;
  st << "relative std of T " << fmt(w.T_relative_std, "%.3g") << (steady ? " <= " : " > ")
     << fmt(thr, "%.3g") << " (max(0.05, 5 sqrt(2/(3N))), the verdict's UNSTEADY_T threshold); "
     << "halves of the window: T = " << fmt(b1.mean) << " and " << fmt(b2.mean) << ", "
     << fmt(drift, "%.2g") << " combined standard errors and " << fmt(100 * diff / w.T_mean, "%.2g")
     << " % apart (drift if > 4 errors and > 0.5 %: " << (no_drift ? "no" : "YES") << ")";
  w.stationarity = st.str();
  return w;
}

// ---------------------------------------------------------------------------------------------
// Jackknife over blocks of time origins, for fits that ob::fit_decay_jackknife does not cover.

struct BlockSums {
  std::size_t n_blocks = 0, n_lags = 0, n_pairs = 0;
  std::vector<cd> S;      // [(p * n_blocks + j) * n_lags + l]
  std::vector<double> c;  // [j * n_lags + l]
  std::vector<cd> total;  // [p * n_lags + l]
  std::vector<double> total_c;
  // l: position in the lag list given to block_sums.
  cd full(std::size_t p, std::size_t l) const { return total[p * n_lags + l] / total_c[l]; }
  cd leave_out(std::size_t p, std::size_t j, std::size_t l) const {
    return (total[p * n_lags + l] - S[(p * n_blocks + j) * n_lags + l]) /
           (total_c[l] - c[j * n_lags + l]);
  }
};

// Sums of x_a(t + lag) conj(x_b(t)) over the time origins of each of n_blocks contiguous blocks
// of [first, last) (origins with t + lag < last), for the given lags and pairs (a, b).
BlockSums block_sums(const std::vector<cd>& x, std::size_t nc, std::size_t first, std::size_t last,
                     const std::vector<std::size_t>& lags, std::size_t n_blocks,
                     const std::vector<std::pair<int, int>>& pairs) {
  BlockSums b;
  const std::size_t n_lags = lags.size();
  b.n_blocks = n_blocks;
  b.n_lags = n_lags;
  b.n_pairs = pairs.size();
  b.S.assign(pairs.size() * n_blocks * n_lags, {0, 0});
  b.c.assign(n_blocks * n_lags, 0);
  b.total.assign(pairs.size() * n_lags, {0, 0});
  b.total_c.assign(n_lags, 0);
  const std::size_t len = last - first;
  for (std::size_t j = 0; j < n_blocks; ++j) {
    const std::size_t t0 = first + j * len / n_blocks, t1 = first + (j + 1) * len / n_blocks;
    for (std::size_t li = 0; li < n_lags; ++li) {
      const std::size_t l = lags[li];
      for (std::size_t t = t0; t < t1 && t + l < last; ++t) {
        for (std::size_t p = 0; p < pairs.size(); ++p) {
          b.S[(p * n_blocks + j) * n_lags + li] +=
              x[(t + l) * nc + static_cast<std::size_t>(pairs[p].first)] *
              std::conj(x[t * nc + static_cast<std::size_t>(pairs[p].second)]);
        }
        b.c[j * n_lags + li] += 1;
      }
      for (std::size_t p = 0; p < pairs.size(); ++p) {
        b.total[p * n_lags + li] += b.S[(p * n_blocks + j) * n_lags + li];
      }
      b.total_c[li] += b.c[j * n_lags + li];
    }
  }
  return b;
}

double jackknife_error(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return kNaN;
  double m = 0;
  for (double e : x) m += e;
  m /= n;
  double s2 = 0;
  for (double e : x) s2 += (e - m) * (e - m);
  return std::sqrt(s2 * (n - 1) / n);
}

// ---------------------------------------------------------------------------------------------

std::string branch_label(th::Branch b) {
  return std::string(th::branch_name(b));
}

th::LinearizedHydrodynamics make_op(double n, double T, double alpha, double a) {
  return th::LinearizedHydrodynamics(n, T, alpha, a);
}

th::LinearizedHydrodynamics make_balance_op(double n, double T, double alpha) {
  if (alpha >= 1.0) return th::LinearizedHydrodynamics(n, T, 1.0, 0.0);
  return th::LinearizedHydrodynamics(n, T, alpha);
}

// Largest-real-part eigenvalue of the longitudinal block (n, T, u_z), with its branch.
std::pair<th::Branch, cd> leading_longitudinal(const th::Spectrum& s) {
  th::Branch best = th::Branch::heat;
  for (th::Branch b : {th::Branch::sound_plus, th::Branch::sound_minus}) {
    if (s[b].eigenvalue.real() > s[best].eigenvalue.real()) best = b;
  }
  return {best, s[best].eigenvalue};
}

// Extract component(s) of the window's samples (all grid rows kept: indices stay valid).
std::vector<cd> components(const std::vector<cd>& A, std::size_t rows,
                           const std::vector<int>& fields) {
  std::vector<cd> out(rows * fields.size());
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t c = 0; c < fields.size(); ++c) {
      out[i * fields.size() + c] = A[i * NF + static_cast<std::size_t>(fields[c])];
    }
  }
  return out;
}

void fill_fit(BranchFit& bf, const ob::JackknifeDecayFit& j, double dt, std::size_t lag_lo,
              std::size_t lag_hi) {
  bf.lag_first = static_cast<double>(lag_lo) * dt;
  bf.lag_last = static_cast<double>(lag_hi) * dt;
  if (!j.fit.ok) {
    bf.ok = false;
    bf.note = "fit failed";
    return;
  }
  bf.gamma = j.fit.gamma;
  bf.omega = j.fit.omega;
  bf.chi2_reduced = j.fit.chi2_reduced;
  if (j.ok) {
    bf.gamma_error = j.gamma_error;
    bf.omega_error = j.omega_error;
    bf.ok = true;
  } else {
    bf.gamma_error = j.fit.gamma_error;
    bf.omega_error = j.fit.omega_error;
    bf.ok = true;
    bf.note = "jackknife not possible (window too short for the lags); formal errors, optimistic";
  }
}

// K = log(C(t0 + t) C(t0)^-1) / t on `fields` (simulation convention), with jackknife errors;
// eigenvalues matched to `theory` (label, simulation-convention eigenvalue): by real part
// (descending) when sort_by_real, else by the permutation nearest in the complex plane.
GeneratorEstimate measure_generator(const std::vector<cd>& A, std::size_t rows,
                                    const WindowChoice& w, std::size_t nb, double dt,
                                    const std::vector<int>& fields, std::size_t l0, std::size_t l,
                                    const th::Matrix5c& Msim,
                                    const std::vector<std::pair<std::string, cd>>& theory,
                                    bool sort_by_real) {
  GeneratorEstimate g;
  g.fields = fields;
  const auto d = static_cast<Eigen::Index>(fields.size());
  g.t0 = static_cast<double>(l0) * dt;
  g.t = static_cast<double>(l) * dt;
  for (Eigen::Index i = 0; i < d; ++i) {
    for (Eigen::Index j = 0; j < d; ++j) g.K_theory.push_back(Msim(fields[i], fields[j]));
  }
  for (const auto& [name, lam] : theory) g.eigenvalues_theory.push_back(lam);
  const std::size_t len = w.last - w.first;
  if (len / nb <= l0 + l) {
    g.note = "window too short: jackknife blocks not longer than t0 + t";
    return g;
  }
  const std::vector<cd> x = components(A, rows, fields);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) pairs.emplace_back(i, j);
  }
  const BlockSums bs =
      block_sums(x, static_cast<std::size_t>(d), w.first, w.last, {l0, l0 + l}, nb, pairs);
  // One estimate from the correlation matrices at the two lags.
  auto estimate = [&](auto&& corr, Eigen::MatrixXcd& K, std::vector<cd>& ev) {
    Eigen::MatrixXcd C0(d, d), C1(d, d);
    for (Eigen::Index i = 0; i < d; ++i) {
      for (Eigen::Index j = 0; j < d; ++j) {
        const std::size_t p = static_cast<std::size_t>(i * d + j);
        C0(i, j) = corr(p, 0);
        C1(i, j) = corr(p, 1);
      }
    }
    const Eigen::FullPivLU<Eigen::MatrixXcd> lu(C0);
    if (!lu.isInvertible()) return false;
    const Eigen::MatrixXcd G = C1 * lu.inverse();
    K = G.log() / g.t;
    if (!K.allFinite()) return false;
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(K, false);
    std::vector<cd> e(es.eigenvalues().data(), es.eigenvalues().data() + d);
    if (sort_by_real) {
      std::sort(e.begin(), e.end(), [](cd p, cd q) { return p.real() > q.real(); });
      ev = e;
    } else {
      std::vector<std::size_t> perm(e.size()), best;
      std::iota(perm.begin(), perm.end(), 0);
      double bd = std::numeric_limits<double>::infinity();
      do {
        double dist = 0;
        for (std::size_t i = 0; i < perm.size(); ++i)
          dist += std::abs(e[perm[i]] - theory[i].second);
        if (dist < bd) bd = dist, best = perm;
      } while (std::next_permutation(perm.begin(), perm.end()));
      ev.clear();
      for (std::size_t i = 0; i < best.size(); ++i) ev.push_back(e[best[i]]);
    }
    return true;
  };
  auto part = [&](cd z) { return sort_by_real ? cd(z.real(), 0.0) : z; };  // shear: real parts
  Eigen::MatrixXcd K;
  if (!estimate([&](std::size_t p, std::size_t li) { return part(bs.full(p, li)); }, K,
                g.eigenvalues)) {
    g.note = "C(t0) singular or log undefined";
    return g;
  }
  for (Eigen::Index i = 0; i < d; ++i) {
    for (Eigen::Index j = 0; j < d; ++j) g.K.push_back(K(i, j));
  }
  std::vector<std::vector<double>> kre(static_cast<std::size_t>(d * d)), kim(kre.size()),
      ere(g.eigenvalues.size()), eim(g.eigenvalues.size());
  for (std::size_t j = 0; j < nb; ++j) {
    Eigen::MatrixXcd Kj;
    std::vector<cd> ej;
    if (!estimate([&](std::size_t p, std::size_t li) { return part(bs.leave_out(p, j, li)); }, Kj,
                  ej)) {
      continue;
    }
    for (Eigen::Index i = 0; i < d * d; ++i) {
      kre[static_cast<std::size_t>(i)].push_back(Kj(i / d, i % d).real());
      kim[static_cast<std::size_t>(i)].push_back(Kj(i / d, i % d).imag());
    }
    for (std::size_t i = 0; i < ej.size(); ++i) {
      ere[i].push_back(ej[i].real());
      eim[i].push_back(ej[i].imag());
    }
  }
  for (std::size_t i = 0; i < kre.size(); ++i) {
    g.K_err_re.push_back(kre[i].size() == nb ? jackknife_error(kre[i]) : kNaN);
    g.K_err_im.push_back(kim[i].size() == nb ? jackknife_error(kim[i]) : kNaN);
  }
  for (std::size_t i = 0; i < ere.size(); ++i) {
    g.eig_err_re.push_back(ere[i].size() == nb ? jackknife_error(ere[i]) : kNaN);
    g.eig_err_im.push_back(eim[i].size() == nb ? jackknife_error(eim[i]) : kNaN);
    g.eigen_label.push_back(theory[i].first);
  }
  g.ok = true;
  return g;
}

// R(t) = [C_xy(t) - C_xy(0) C_yy(t) / C_yy(0)] / C_yy(t) (real parts) for lags 0 .. L-1 with
// jackknife errors, and its slope through the origin over lags [l0, l1].
LiftUpResponse lift_up_response(const std::vector<cd>& A, std::size_t rows, const WindowChoice& w,
                                std::size_t nb, double dt, std::size_t L, std::size_t l0,
                                std::size_t l1, double shear_rate) {
  LiftUpResponse r;
  r.slope_theory = -shear_rate;
  l1 = std::min(l1, L - 1);
  if (l1 < l0 + 3 || (w.last - w.first) / nb <= L) {
    r.note = "window too short";
    return r;
  }
  const std::vector<cd> x = components(A, rows, {F_UX, F_UY});
  std::vector<std::size_t> lags(L);
  std::iota(lags.begin(), lags.end(), 0);
  const BlockSums bs = block_sums(x, 2, w.first, w.last, lags, nb, {{0, 1}, {1, 1}});
  auto response = [&](auto&& corr, std::vector<double>& R) {
    R.assign(L, 0.0);
    const double cxy0 = corr(0, 0), cyy0 = corr(1, 0);
    for (std::size_t l = 1; l < L; ++l) {
      const double cyy = corr(1, l);
      R[l] = (corr(0, l) - cxy0 * cyy / cyy0) / cyy;
    }
    double num = 0, den = 0;
    for (std::size_t l = l0; l <= l1; ++l) {
      const double t = static_cast<double>(l) * dt;
      num += R[l] * t;
      den += t * t;
    }
    return num / den;
  };
  r.slope = response([&](std::size_t p, std::size_t l) { return bs.full(p, l).real(); }, r.R);
  std::vector<std::vector<double>> Rj(L);
  std::vector<double> sj;
  for (std::size_t j = 0; j < nb; ++j) {
    std::vector<double> R;
    sj.push_back(
        response([&](std::size_t p, std::size_t l) { return bs.leave_out(p, j, l).real(); }, R));
    for (std::size_t l = 0; l < L; ++l) Rj[l].push_back(R[l]);
  }
  r.slope_error = jackknife_error(sj);
  for (std::size_t l = 0; l < L; ++l) {
    r.t.push_back(static_cast<double>(l) * dt);
    r.R_error.push_back(jackknife_error(Rj[l]));
  }
  r.fit_first = static_cast<double>(l0) * dt;
  r.fit_last = static_cast<double>(l1) * dt;
  r.ok = std::isfinite(r.slope);
  return r;
}

}  // namespace

const char* mode_field_label(int f) {
  return (f >= 0 && f < NF) ? kFieldNames[f] : "?";
}

// ---------------------------------------------------------------------------------------------
// Reading a run directory.

ModeSeries read_mode_series(const fs::path& dir, int stage) {
  ModeSeries s;
  s.name = dir.filename().string();
  if (s.name.empty()) s.name = dir.parent_path().filename().string();
  const fs::path ts = dir / "timeseries.csv";
  if (!fs::exists(ts)) throw std::runtime_error("no " + ts.string() + " (not a run directory?)");
  // N and box: summary.json when the run has one, else the effective config.toml.
  if (fs::exists(dir / "summary.json")) {
    const json summary = io::read_json(dir / "summary.json");
    s.N = summary.at("N").get<std::size_t>();
    s.box = summary.at("box").get<double>();
  } else if (fs::exists(dir / "config.toml")) {
    const io::RunConfig cfg = io::load_config(dir / "config.toml");
    if (!cfg.system.N) throw std::runtime_error(dir.string() + "/config.toml: no system.N");
    s.N = static_cast<std::size_t>(*cfg.system.N);
    s.box = cfg.box_length();
  } else {
    throw std::runtime_error("neither summary.json nor config.toml in " + dir.string());
  }
  s.density = static_cast<double>(s.N) / (s.box * s.box * s.box);
  const io::CsvTable table = io::read_csv(ts);
  const std::vector<double> st = table.column_as_double("stage");
  if (st.empty()) throw std::runtime_error(ts.string() + ": no samples");
  const double want =
      stage < 0 ? *std::max_element(st.begin(), st.end()) : static_cast<double>(stage);
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < st.size(); ++r) {
    if (st[r] == want) rows.push_back(r);
  }
  if (rows.empty()) {
    throw std::runtime_error(ts.string() + ": no samples of stage " + std::to_string(stage));
  }
  s.stage = static_cast<int>(want);
  try {
    if (fs::exists(dir / "config.toml")) {
      const io::RunConfig cfg = io::load_config(dir / "config.toml");
      if (static_cast<std::size_t>(s.stage) < cfg.stages.size()) {
        s.stage_name = cfg.stages[static_cast<std::size_t>(s.stage)].name;
      }
    }
  } catch (...) {
  }
  auto column = [&](const std::string& c) {
    const std::vector<double> all = table.column_as_double(c);
    std::vector<double> v;
    v.reserve(rows.size());
    for (std::size_t r : rows) v.push_back(all[r]);
    return v;
  };
  s.time = column("time");
  s.collisions = column("collisions");
  s.T = column("T");
  s.alpha = column("alpha").back();
  s.shear_rate = column("shear_rate").back();
  // Mode numbers from the column names: mode_n_re (m = 1), mode_n_m<m>_re.
  for (const std::string& c : table.columns) {
    if (c == "mode_n_re") {
      s.m.push_back(1);
    } else if (c.rfind("mode_n_m", 0) == 0 && c.size() > 11 && c.substr(c.size() - 3) == "_re") {
      s.m.push_back(std::stoi(c.substr(8, c.size() - 11)));
    }
  }
  std::sort(s.m.begin(), s.m.end());
  if (s.m.empty()) throw std::runtime_error(ts.string() + ": no mode columns (mode_n_re ...)");
  const std::size_t n = rows.size();
  for (int m : s.m) {
    std::vector<cd> amp(n * NF);
    std::vector<double> fl(n * NF);
    for (int f = 0; f < NF; ++f) {
      std::string stem = std::string("mode_") + kFieldNames[f];
      if (m != 1) stem += "_m" + std::to_string(m);
      const std::vector<double> re = column(stem + "_re"), im = column(stem + "_im"),
                                flo = column(stem + "_floor");
      for (std::size_t i = 0; i < n; ++i) {
        amp[i * NF + static_cast<std::size_t>(f)] = {re[i], im[i]};
        fl[i * NF + static_cast<std::size_t>(f)] = flo[i];
      }
    }
    s.amplitude.push_back(std::move(amp));
    s.floor.push_back(std::move(fl));
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// The analysis.

ModeAnalysis analyse_modes(const ModeSeries& s, const ModeAnalysisOptions& opt) {
  if (s.samples() < 16) throw std::invalid_argument("mode analysis: fewer than 16 samples");
  ModeAnalysis out;
  out.name = s.name;
  out.N = s.N;
  out.box = s.box;
  out.density = s.density;
  out.alpha = s.alpha;
  out.shear_rate = s.shear_rate;
  out.stage = s.stage;
  out.stage_name = s.stage_name;
  out.samples = s.samples();
  std::vector<std::size_t> mj;
  const std::vector<int> want = opt.m.empty() ? s.m : opt.m;
  for (int m : want) {
    const auto it = std::find(s.m.begin(), s.m.end(), m);
    if (it == s.m.end()) {
      std::string have;
      for (int x : s.m) {
        if (!have.empty()) have += ',';
        have += std::to_string(x);
      }
      throw std::invalid_argument("mode m = " + std::to_string(m) +
                                  " is not in the run (modes stored: " + have + ")");
    }
    mj.push_back(static_cast<std::size_t>(it - s.m.begin()));
  }

  const Grid g = uniform_grid(s, mj);
  out.dt = g.dt;
  out.resampled = g.resampled;
  out.sampling = g.how;
  out.grid_samples = g.t.size();
  out.window = choose_window(g, s.N, opt);
  const WindowChoice& w = out.window;
  if (!w.ok) out.notes.push_back("no usable stationary window: " + w.stationarity);
  if (w.ok && !w.stationary) {
    out.notes.push_back(
        "the window is NOT stationary (" + w.stationarity +
        "): correlations are averages over a changing state and the comparison with the linear "
        "theory about a steady state is not meaningful; see the growth section");
  }

  // Theory state.
  TheoryState& ts = out.theory;
  const double T_th = w.ok ? w.T_mean : mean_of(s.T, 0, s.T.size());
  ts.T = T_th;
  ts.shear_rate = s.shear_rate;
  try {
    const th::LinearizedHydrodynamics op = make_op(s.density, T_th, s.alpha, s.shear_rate);
    const th::Coefficients& c = op.coefficients().value;
    ts.nu = op.kinematic_viscosity();
    ts.heating_imbalance = op.heating_imbalance();
    ts.heating_imbalance_relative = c.zeta0 > 0 ? ts.heating_imbalance / (c.zeta0 * T_th) : kNaN;
    ts.shear_rate_balance =
        s.alpha < 1.0 ? th::energy_balance_shear_rate(s.density, T_th, s.alpha) : 0.0;
    ts.T_balance = (s.alpha < 1.0 && s.shear_rate != 0.0)
                       ? th::energy_balance_temperature(s.density, s.shear_rate, s.alpha)
                       : kNaN;
    ts.collision_frequency = 4.0 * std::sqrt(std::numbers::pi * T_th) * s.density * c.chi;
    ts.lag_first = kMeanFreeTimesSkipped / ts.collision_frequency;
    ts.ok = true;
  } catch (const std::exception& e) {
    ts.ok = false;
    ts.error = e.what();
    out.notes.push_back(std::string("theory not available: ") + e.what());
  }

  for (std::size_t q = 0; q < mj.size(); ++q) {
    ModeResult mr;
    mr.m = s.m[mj[q]];
    mr.k = 2.0 * std::numbers::pi * mr.m / s.box;
    const double k = mr.k;
    std::optional<th::LinearizedHydrodynamics> op, opb;
    std::optional<th::Spectrum> sp, spb;
    if (ts.ok) {
      op.emplace(make_op(s.density, T_th, s.alpha, s.shear_rate));
      opb.emplace(make_balance_op(s.density, T_th, s.alpha));
      sp.emplace(th::spectrum(*op, k));
      spb.emplace(th::spectrum(*opb, k));
      for (th::Branch b : th::kAllBranches) {
        mr.spectrum.emplace_back(branch_label(b), (*sp)[b].eigenvalue);
        mr.spectrum_balance.emplace_back(branch_label(b), (*spb)[b].eigenvalue);
      }
      const th::TransientGain tg = th::transient_gain(*op, k);
      mr.lift_up_gain = tg.lift_up_gain;
      mr.lift_up_time = tg.lift_up_time;
      mr.gain_bounded = tg.bounded;
      mr.max_gain = tg.max_gain;
      mr.time_of_max = tg.time_of_max;
    }

    // --- Correlations over the window.
    const std::vector<cd>& A = g.A[q];
    const std::size_t rows = g.t.size();
    if (opt.correlations && w.ok && ts.ok) {
      const std::size_t len = w.last - w.first;
      const std::size_t nb = opt.jackknife_blocks;
      const double dt = g.dt;
      // Decay times of the branches the sampling resolves.
      double tau_max = 0;
      std::vector<std::string> unresolved;
      for (th::Branch b : th::kAllBranches) {
        const cd lam = (*sp)[b].eigenvalue;
        const bool res = lam.real() < 0 && -1.0 / lam.real() >= 2 * dt &&
                         std::abs(lam.imag()) * dt <= std::numbers::pi / 2;
        if (res) {
          tau_max = std::max(tau_max, -1.0 / lam.real());
        } else if (lam.real() < 0) {
          unresolved.push_back(branch_label(b));
        }
      }
      const std::size_t lag_cap = len / (nb + 1);
      std::size_t nl = static_cast<std::size_t>(std::ceil(kDecayTimesFitted * tau_max / dt)) + 1;
      if (tau_max == 0) nl = std::max<std::size_t>(8, lag_cap);
      nl = std::min(nl, lag_cap);
      nl = std::min(nl, kMaxLags);
      if (!unresolved.empty()) {
        std::string u;
        for (const auto& x : unresolved) {
          if (!u.empty()) u += ", ";
          u += x;
        }
        mr.correlation_note = "sampling interval dt = " + fmt(dt) +
                              " too long to resolve branch(es) " + u +
                              " (decay time < 2 dt or period < 4 dt). ";
      }
      if (nl < kMinFitPoints + 2) {
        mr.correlation_note += "window too short for correlations (" + std::to_string(len) +
                               " samples, at most " + std::to_string(lag_cap) + " lags)";
      } else {
        if (nl < static_cast<std::size_t>(std::ceil(kDecayTimesFitted * tau_max / dt))) {
          mr.correlation_note += "lags capped at " + fmt(static_cast<double>(nl - 1) * dt) +
                                 " by the window (jackknife blocks must be longer than the "
                                 "longest lag; the slowest branch decays in " +
                                 fmt(tau_max) + "). ";
        }
        mr.correlations = true;
        ob::CorrelationOptions co;
        co.first = w.first;
        co.last = w.last;
        co.max_lag = nl - 1;
        mr.C = ob::time_correlation(A, NF, dt, co);
        const std::size_t L = mr.C.n_lags;
        th::Matrix5c C0;
        Eigen::Matrix<double, 5, 5> V0;  // variance of C(0) elements
        for (int a = 0; a < NF; ++a) {
          for (int b = 0; b < NF; ++b) {
            const std::size_t i = mr.C.index(0, a, b);
            C0(a, b) = mr.C.value[i];
            V0(a, b) = mr.C.err_re[i] * mr.C.err_re[i] + mr.C.err_im[i] * mr.C.err_im[i];
          }
        }
        mr.predicted.assign(mr.C.value.size(), {0, 0});
        mr.predicted_error.assign(mr.C.value.size(), 0.0);
        mr.predicted_balance.assign(mr.C.value.size(), {0, 0});
        for (std::size_t l = 0; l < L; ++l) {
          const th::Matrix5c G = th::simulation_propagator(*op, k, mr.C.time(l));
          const th::Matrix5c P = G * C0;
          const th::Matrix5c Pb = th::simulation_propagator(*opb, k, mr.C.time(l)) * C0;
          for (int a = 0; a < NF; ++a) {
            for (int b = 0; b < NF; ++b) {
              double v = 0;
              for (int c = 0; c < NF; ++c) v += std::norm(G(a, c)) * V0(c, b);
              mr.predicted[mr.C.index(l, a, b)] = P(a, b);
              mr.predicted_balance[mr.C.index(l, a, b)] = Pb(a, b);
              mr.predicted_error[mr.C.index(l, a, b)] = std::sqrt(v);
            }
          }
        }
        const std::size_t lag_lo =
            std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(ts.lag_first / dt - 1e-9)));
        // Agreement per element (run state and energy-balance state).
        auto agreement = [&](const std::vector<cd>& pred) {
          std::vector<ElementAgreement> out_ag;
          for (int a = 0; a < NF; ++a) {
            for (int b = 0; b < NF; ++b) {
              ElementAgreement ea;
              ea.a = a;
              ea.b = b;
              ea.imaginary = (a == F_UZ) != (b == F_UZ);
              double z2 = 0, f2 = 0;
              std::size_t cnt = 0;
              for (std::size_t l = lag_lo; l < L; ++l) {
                const std::size_t i = mr.C.index(l, a, b);
                const double mv = ea.imaginary ? mr.C.value[i].imag() : mr.C.value[i].real();
                const double pv = ea.imaginary ? pred[i].imag() : pred[i].real();
                const double em = ea.imaginary ? mr.C.err_im[i] : mr.C.err_re[i];
                const double ef = ea.imaginary ? mr.C.err_re[i] : mr.C.err_im[i];
                const double fv = ea.imaginary ? mr.C.value[i].real() : mr.C.value[i].imag();
                const double e = std::hypot(em, mr.predicted_error[i]);
                if (e > 0) z2 += (mv - pv) * (mv - pv) / (e * e);
                if (ef > 0) f2 += fv * fv / (ef * ef);
                ++cnt;
              }
              ea.lags = cnt;
              ea.rms_z = cnt ? std::sqrt(z2 / static_cast<double>(cnt)) : kNaN;
              ea.forbidden_rms_z = (cnt && a != b) ? std::sqrt(f2 / static_cast<double>(cnt)) : 0;
              out_ag.push_back(ea);
            }
          }
          return out_ag;
        };
        mr.agreement = agreement(mr.predicted);
        mr.agreement_balance = agreement(mr.predicted_balance);

        // --- Branch fits.
        auto lag_hi_for = [&](double tau, double times) {
          std::size_t hi = static_cast<std::size_t>(std::ceil(times * tau / dt));
          return std::min(hi, L - 1);
        };
        auto resolved = [&](cd lam) {
          return lam.real() < 0 && -1.0 / lam.real() >= 2 * dt &&
                 std::abs(lam.imag()) * dt <= std::numbers::pi / 2;
        };
        auto why_not = [&](cd lam, std::size_t hi) {
          if (!resolved(lam)) {
            return std::string("not resolved by the sampling (decay time < 2 dt or period < 4 dt)");
          }
          return "too few lags between t0 = " + fmt(lag_lo * dt) +
                 " and the end of the fit range " + fmt(hi * dt) + " (at least " +
                 std::to_string(kMinFitPoints) +
                 " needed): the branch decays within the kinetic time or the window caps the lags";
        };
        // Shear: exponential fits of C_uy,uy, and of C_ux,ux when a = 0 (under shear C_ux,ux is
        // e^{-nu k^2 t} (C_xx(0) - a t C_yx(0)), not one exponential: see the generator).
        for (const int f : {F_UY, F_UX}) {
          if (f == F_UX && s.shear_rate != 0.0) continue;
          BranchFit bf;
          const th::Branch b = f == F_UY ? th::Branch::shear_y : th::Branch::shear_x;
          bf.branch = branch_label(b);
          bf.eigenvalue = (*sp)[b].eigenvalue;
          bf.eigenvalue_balance = (*spb)[b].eigenvalue;
          bf.theory_gamma = -bf.eigenvalue.real();
          bf.theory_omega = 0;
          bf.resolved = resolved(bf.eigenvalue);
          const std::size_t hi = lag_hi_for(-1.0 / bf.eigenvalue.real(), kExpDecayTimes);
          bf.method = std::string("C_") + kFieldNames[f] + "," + kFieldNames[f] +
                      "(t) = B exp((-gamma + i omega) t), lags " + fmt(lag_lo * dt) + " to " +
                      fmt(hi * dt);
          if (bf.resolved && hi >= lag_lo + kMinFitPoints) {
            const std::vector<cd> x = components(A, rows, {f});
            ob::CorrelationOptions o = co;
            o.max_lag = hi;
            fill_fit(bf,
                     ob::fit_decay_jackknife(x, 1, dt, 0, 0, ob::DecayModel::complex_exponential, o,
                                             nb, lag_lo),
                     dt, lag_lo, hi);
          } else {
            bf.note = why_not(bf.eigenvalue, hi);
          }
          mr.branches.push_back(bf);
        }
        // Sound: C_uz,uz as a damped oscillation.
        {
          BranchFit bf;
          bf.branch = "sound";
          bf.eigenvalue = (*sp)[th::Branch::sound_plus].eigenvalue;
          bf.eigenvalue_balance = (*spb)[th::Branch::sound_plus].eigenvalue;
          bf.theory_gamma = -bf.eigenvalue.real();
          bf.theory_omega = std::abs(bf.eigenvalue.imag());
          bf.resolved = resolved(bf.eigenvalue);
          const double tau = bf.eigenvalue.real() < 0 ? -1.0 / bf.eigenvalue.real() : 0;
          const double period = bf.theory_omega > 0 ? 2 * std::numbers::pi / bf.theory_omega : 0;
          const std::size_t hi = lag_hi_for(std::max(tau, 0.5 * period), kPairDecayTimes);
          bf.method = "C_uz,uz(t) = e^{-gamma t}(B+ e^{i omega t} + B- e^{-i omega t}), lags " +
                      fmt(lag_lo * dt) + " to " + fmt(hi * dt);
          if (bf.theory_omega == 0) {
            bf.note = "theory: the sound pair is overdamped (two real roots) at this k";
          }
          if (bf.resolved && hi >= lag_lo + kMinFitPoints) {
            const std::vector<cd> x = components(A, rows, {F_UZ});
            ob::CorrelationOptions o = co;
            o.max_lag = hi;
            fill_fit(bf,
                     ob::fit_decay_jackknife(x, 1, dt, 0, 0, ob::DecayModel::conjugate_pair, o, nb,
                                             lag_lo),
                     dt, lag_lo, hi);
          } else {
            if (!bf.note.empty()) bf.note += "; ";
            bf.note += why_not(bf.eigenvalue, hi);
          }
          mr.branches.push_back(bf);
        }
        // Projections on the longitudinal branches.
        {
          // The run state's eigenvectors, unless one of its longitudinal roots grows (the run
          // state is not steady in the theory): then the energy-balance state's.
          const bool run_grows = leading_longitudinal(*sp).second.real() >= 0;
          const bool use_balance = run_grows && leading_longitudinal(*spb).second.real() < 0;
          const th::Spectrum& spp = use_balance ? *spb : *sp;
          const auto P = th::longitudinal_projectors(use_balance ? *opb : *op, k);
          mr.projector_condition = P[0].condition;
          for (const auto& pj : P) {
            BranchFit bf;
            bf.branch = branch_label(pj.branch);
            bf.eigenvalue = (*sp)[pj.branch].eigenvalue;
            bf.eigenvalue_balance = (*spb)[pj.branch].eigenvalue;
            const cd lam = spp[pj.branch].eigenvalue;  // the state projected on
            bf.theory_gamma = -lam.real();
            bf.theory_omega = -lam.imag();
            bf.resolved = resolved(lam);
            const double tau = lam.real() < 0 ? -1.0 / lam.real() : 1e300;
            const std::size_t hi = lag_hi_for(tau, kExpDecayTimes);
            bf.method = std::string(
                            "projection p = l . (A_n, A_T, A_uz) on the left "
                            "eigenvector of the ") +
                        (use_balance ? "ENERGY-BALANCE state (the run state's heat mode grows; "
                                       "theory gamma, omega are the balance state's)"
                                     : "run state") +
                        "; <p(t) p(0)*> = B exp((-gamma + i omega) t), lags " + fmt(lag_lo * dt) +
                        " to " + fmt(hi * dt);
            if (!pj.valid) {
              bf.note = "eigenvectors nearly parallel (exceptional point; condition " +
                        fmt(pj.condition, "%.3g") + "): no projection";
            } else if (lam.real() >= 0) {
              bf.resolved = false;
              bf.note = "theory: growing at this k; a stationary autocorrelation cannot follow it";
            } else if (bf.resolved && hi >= lag_lo + kMinFitPoints) {
              std::vector<cd> x(rows);
              for (std::size_t i = 0; i < rows; ++i) {
                cd v = 0;
                for (int c = 0; c < 3; ++c) {
                  v +=
                      pj.left(c) * A[i * NF + static_cast<std::size_t>(th::kLongitudinalFields[c])];
                }
                x[i] = v;
              }
              ob::CorrelationOptions o = co;
              o.max_lag = hi;
              fill_fit(bf,
                       ob::fit_decay_jackknife(x, 1, dt, 0, 0, ob::DecayModel::complex_exponential,
                                               o, nb, lag_lo),
                       dt, lag_lo, hi);
            } else {
              bf.note = why_not(lam, hi);
            }
            mr.branches.push_back(bf);
          }
        }
        // G(t - t0) C(t0): the theory anchored after the kinetic short-time decay.
        {
          th::Matrix5c Ct0;
          for (int a = 0; a < NF; ++a) {
            for (int b = 0; b < NF; ++b) Ct0(a, b) = mr.C.value[mr.C.index(lag_lo, a, b)];
          }
          mr.predicted_t0.assign(mr.C.value.size(), {0, 0});
          for (std::size_t l = lag_lo; l < L; ++l) {
            const th::Matrix5c P =
                th::simulation_propagator(*op, k, static_cast<double>(l - lag_lo) * dt) * Ct0;
            for (int a = 0; a < NF; ++a) {
              for (int b = 0; b < NF; ++b) mr.predicted_t0[mr.C.index(l, a, b)] = P(a, b);
            }
          }
        }
        // Measured generators of the two blocks.
        {
          const th::Matrix5c Ms = th::simulation_operator(*op, k);
          const double tau_s = 1.0 / (ts.nu * k * k);
          const std::size_t ls =
              std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(0.5 * tau_s / dt)));
          mr.shear_generator =
              measure_generator(A, rows, w, nb, dt, {F_UX, F_UY}, lag_lo, ls, Ms,
                                {{"shear (slower)", (*sp)[th::Branch::shear_x].eigenvalue},
                                 {"shear (faster)", (*sp)[th::Branch::shear_y].eigenvalue}},
                                true);
          mr.shear_generator.block = "shear";
          double fastest = 0;
          for (th::Branch b : {th::Branch::heat, th::Branch::sound_plus, th::Branch::sound_minus}) {
            fastest = std::max(fastest, std::abs((*sp)[b].eigenvalue));
          }
          const std::size_t ll =
              std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(0.5 / fastest / dt)));
          mr.longitudinal_generator =
              measure_generator(A, rows, w, nb, dt, {F_N, F_T, F_UZ}, lag_lo, ll, Ms,
                                {{"heat", std::conj((*sp)[th::Branch::heat].eigenvalue)},
                                 {"sound+", std::conj((*sp)[th::Branch::sound_plus].eigenvalue)},
                                 {"sound-", std::conj((*sp)[th::Branch::sound_minus].eigenvalue)}},
                                false);
          mr.longitudinal_generator.block = "longitudinal";
          mr.lift_up =
              lift_up_response(A, rows, w, nb, dt, L, lag_lo,
                               static_cast<std::size_t>(std::ceil(tau_s / dt)), s.shear_rate);
        }
      }
    } else if (!opt.correlations) {
      mr.correlation_note = "correlations not computed (growth only)";
    } else {
      mr.correlation_note = "no correlations: no usable window or no theory";
    }

    // --- Growth from the raw samples of the stage.
    const std::size_t n = s.samples();
    for (int f = 0; f < NF; ++f) {
      GrowthComparison gc;
      gc.m = mr.m;
      gc.field = kFieldNames[f];
      std::vector<double> amp(n), fl(n);
      for (std::size_t i = 0; i < n; ++i) {
        amp[i] = std::abs(s.amplitude[mj[q]][i * NF + static_cast<std::size_t>(f)]);
        fl[i] = s.floor[mj[q]][i * NF + static_cast<std::size_t>(f)];
      }
      gc.departure = ob::first_departure(amp, fl);
      if (gc.departure) {
        gc.departure_time = s.time[*gc.departure];
        gc.departure_collisions = s.collisions[*gc.departure];
        // The first growth episode only: the fit's series ends where the amplitude, smoothed
        // over 5 samples, has fallen below half its running maximum since the departure (a
        // structure that comes and goes must not be fitted across its cycles; the saturation
        // level of the fit is then that of the first episode).
        std::size_t end = n;
        {
          double runmax = 0;
          for (std::size_t i = *gc.departure; i < n; ++i) {
            const std::size_t a0 = i >= 2 ? i - 2 : 0, a1 = std::min(n, i + 3);
            double sm = 0;
            for (std::size_t j = a0; j < a1; ++j) sm += amp[j];
            sm /= static_cast<double>(a1 - a0);
            runmax = std::max(runmax, sm);
            if (sm < 0.5 * runmax) {
              end = i;
              break;
            }
          }
        }
        gc.episode_end_time = end < n ? s.time[end] : s.time.back();
        gc.fit = ob::fit_growth_rate(std::span<const double>(s.time).first(end),
                                     std::span<const double>(amp).first(end),
                                     std::span<const double>(fl).first(end));
      } else {
        gc.fit.reason = "never leaves the noise floor (3 floors for 5 samples)";
      }
      // Theory at the state of the growth: the mean T of the fitted window, else around the
      // departure, else (never departs) the stationary window's.
      gc.T_fit = gc.fit.ok      ? mean_of(s.T, gc.fit.first, gc.fit.last)
                 : gc.departure ? mean_of(s.T, *gc.departure >= 2 ? *gc.departure - 2 : 0,
                                          std::min(n, *gc.departure + 3))
                                : T_th;
      if (gc.fit.ok) {
        gc.fit_t_first = s.time[gc.fit.first];
        gc.fit_t_last = s.time[gc.fit.last - 1];
      }
      if (gc.fit.split) {
        gc.plateau_time = s.time[std::min(gc.fit.plateau_first, n - 1)];
        gc.growth_resumes_time = s.time[std::min(gc.fit.plateau_last, n - 1)];
      }
      if (gc.fit.after_ok) {
        gc.after_t_first = s.time[gc.fit.after_first];
        gc.after_t_last = s.time[gc.fit.after_last - 1];
      }
      if (ts.ok) {
        try {
          const auto opg = make_op(s.density, gc.T_fit, s.alpha, s.shear_rate);
          const auto opgb = make_balance_op(s.density, gc.T_fit, s.alpha);
          const th::Spectrum sg = th::spectrum(opg, mr.k), sgb = th::spectrum(opgb, mr.k);
          if (f == F_UX || f == F_UY) {
            gc.theory_branch = f == F_UX ? "shear_x" : "shear_y";
            gc.theory_eigenvalue = sg[th::Branch::shear_x].eigenvalue;
            gc.theory_eigenvalue_balance = sgb[th::Branch::shear_x].eigenvalue;
          } else {
            const auto [b, lam] = leading_longitudinal(sg);
            gc.theory_branch = branch_label(b);
            gc.theory_eigenvalue = lam;
            gc.theory_eigenvalue_balance = leading_longitudinal(sgb).second;
          }
          const th::TransientGain tg = th::transient_gain(opg, mr.k);
          gc.lift_up_gain = tg.lift_up_gain;
          gc.lift_up_time = tg.lift_up_time;
          gc.gain_bounded = tg.bounded;
          gc.max_gain = tg.max_gain;
          gc.time_of_max = tg.time_of_max;
        } catch (const std::exception&) {
        }
      }
      mr.growth.push_back(gc);
    }
    out.modes.push_back(std::move(mr));
  }

  out.series_time = s.time;
  out.series_T = s.T;
  for (std::size_t q = 0; q < mj.size(); ++q) {
    std::vector<double> amp(s.samples() * NF);
    for (std::size_t i = 0; i < amp.size(); ++i) amp[i] = std::abs(s.amplitude[mj[q]][i]);
    out.series_amp.push_back(std::move(amp));
    out.series_floor.push_back(s.floor[mj[q]]);
  }
  // The first departure.
  for (std::size_t q = 0; q < out.modes.size(); ++q) {
    for (std::size_t f = 0; f < out.modes[q].growth.size(); ++f) {
      const GrowthComparison& gc = out.modes[q].growth[f];
      if (!gc.departure) continue;
      if (!out.first_departure || gc.departure_time < out.modes[out.first_departure->first]
                                                          .growth[out.first_departure->second]
                                                          .departure_time) {
        out.first_departure = std::make_pair(q, f);
      }
    }
  }
  if (g.resampled) out.notes.push_back(g.how);
  return out;
}

ModeAnalysis analyse_modes(const fs::path& run_dir, const ModeAnalysisOptions& options) {
  ModeAnalysis a = analyse_modes(read_mode_series(run_dir), options);
  a.dir = run_dir;
  return a;
}

// ---------------------------------------------------------------------------------------------
// Output.

namespace {

json complex_json(cd z) {
  return json{{"re", num(z.real())}, {"im", num(z.imag())}};
}

json branch_json(const BranchFit& b) {
  json j;
  j["branch"] = b.branch;
  j["method"] = b.method;
  j["eigenvalue"] = complex_json(b.eigenvalue);
  j["eigenvalue_balance"] = complex_json(b.eigenvalue_balance);
  j["theory_gamma"] = num(b.theory_gamma);
  j["theory_omega"] = num(b.theory_omega);
  j["resolved"] = b.resolved;
  j["ok"] = b.ok;
  j["gamma"] = b.ok ? num(b.gamma) : json(nullptr);
  j["gamma_error"] = b.ok ? num(b.gamma_error) : json(nullptr);
  j["omega"] = b.ok ? num(b.omega) : json(nullptr);
  j["omega_error"] = b.ok ? num(b.omega_error) : json(nullptr);
  j["gamma_ratio"] = b.ok && b.theory_gamma != 0 ? num(b.gamma / b.theory_gamma) : json(nullptr);
  j["omega_ratio"] = b.ok && b.theory_omega != 0 ? num(b.omega / b.theory_omega) : json(nullptr);
  j["lag_first"] = num(b.lag_first);
  j["lag_last"] = num(b.lag_last);
  j["chi2_reduced"] = b.ok ? num(b.chi2_reduced) : json(nullptr);
  j["note"] = b.note;
  return j;
}

json growth_json(const GrowthComparison& g) {
  json j;
  j["m"] = g.m;
  j["field"] = g.field;
  j["departs"] = g.departure.has_value();
  j["departure_time"] = g.departure ? num(g.departure_time) : json(nullptr);
  j["departure_collisions"] = g.departure ? num(g.departure_collisions) : json(nullptr);
  j["growth_fit"] = g.fit.ok ? json("ok") : json(g.fit.reason);
  j["rate"] = g.fit.ok ? num(g.fit.rate) : json(nullptr);
  j["rate_error"] = g.fit.ok ? num(g.fit.rate_error) : json(nullptr);
  j["fit_first"] = g.fit.ok ? json(g.fit.first) : json(nullptr);
  j["fit_last"] = g.fit.ok ? json(g.fit.last) : json(nullptr);
  j["fit_intercept"] = g.fit.ok ? num(g.fit.intercept) : json(nullptr);
  j["fit_t_first"] = g.fit.ok ? num(g.fit_t_first) : json(nullptr);
  j["fit_t_last"] = g.fit.ok ? num(g.fit_t_last) : json(nullptr);
  j["episode_end_time"] = g.departure ? num(g.episode_end_time) : json(nullptr);
  // Plateau split (mode_growth.hpp): the window was cut where the rise levelled off; the later
  // growth, when long enough, is fitted separately (after_plateau_rate).
  j["plateau_split"] = g.fit.split;
  j["plateau_time"] = g.fit.split ? num(g.plateau_time) : json(nullptr);
  j["growth_resumes_time"] = g.fit.split ? num(g.growth_resumes_time) : json(nullptr);
  j["after_plateau_rate"] = g.fit.after_ok ? num(g.fit.after_rate) : json(nullptr);
  j["after_plateau_rate_error"] = g.fit.after_ok ? num(g.fit.after_rate_error) : json(nullptr);
  j["after_plateau_t_first"] = g.fit.after_ok ? num(g.after_t_first) : json(nullptr);
  j["after_plateau_t_last"] = g.fit.after_ok ? num(g.after_t_last) : json(nullptr);
  j["T_fit"] = num(g.T_fit);
  j["theory_branch"] = g.theory_branch;
  j["theory_eigenvalue"] = complex_json(g.theory_eigenvalue);
  j["theory_eigenvalue_balance"] = complex_json(g.theory_eigenvalue_balance);
  j["lift_up_gain"] = num(g.lift_up_gain);
  j["lift_up_time"] = num(g.lift_up_time);
  j["gain_bounded"] = g.gain_bounded;
  j["max_gain"] = g.gain_bounded ? num(g.max_gain) : json(nullptr);
  j["time_of_max"] = g.gain_bounded ? num(g.time_of_max) : json(nullptr);
  return j;
}

json generator_json(const GeneratorEstimate& g) {
  json j;
  j["block"] = g.block;
  std::vector<std::string> f;
  for (int x : g.fields) f.push_back(kFieldNames[x]);
  j["fields"] = f;
  j["ok"] = g.ok;
  j["t0"] = num(g.t0);
  j["t"] = num(g.t);
  j["note"] = g.note;
  json K = json::array();
  const std::size_t d = g.fields.size();
  for (std::size_t i = 0; i < d * d && i < g.K_theory.size(); ++i) {
    json e;
    e["a"] = kFieldNames[g.fields[i / d]];
    e["b"] = kFieldNames[g.fields[i % d]];
    e["theory"] = complex_json(g.K_theory[i]);
    if (g.ok) {
      e["measured"] = complex_json(g.K[i]);
      e["error_re"] = num(g.K_err_re[i]);
      e["error_im"] = num(g.K_err_im[i]);
    }
    K.push_back(e);
  }
  j["K"] = K;
  json ev = json::array();
  for (std::size_t i = 0; i < g.eigenvalues_theory.size(); ++i) {
    json e;
    e["label"] = i < g.eigen_label.size() ? g.eigen_label[i] : "";
    e["theory"] = complex_json(g.eigenvalues_theory[i]);
    if (g.ok) {
      e["measured"] = complex_json(g.eigenvalues[i]);
      e["error_re"] = num(g.eig_err_re[i]);
      e["error_im"] = num(g.eig_err_im[i]);
    }
    ev.push_back(e);
  }
  j["eigenvalues"] = ev;
  return j;
}

json lift_up_json(const LiftUpResponse& r, bool with_series) {
  json j;
  j["ok"] = r.ok;
  j["note"] = r.note;
  j["slope"] = r.ok ? num(r.slope) : json(nullptr);
  j["slope_error"] = r.ok ? num(r.slope_error) : json(nullptr);
  j["slope_theory"] = num(r.slope_theory);
  j["fit_first"] = num(r.fit_first);
  j["fit_last"] = num(r.fit_last);
  if (with_series && r.ok) {
    json R = json::array(), E = json::array();
    for (std::size_t i = 0; i < r.R.size(); ++i) {
      R.push_back(num(r.R[i]));
      E.push_back(num(r.R_error[i]));
    }
    j["t"] = r.t;
    j["R"] = R;
    j["R_error"] = E;
  }
  return j;
}

json window_json(const WindowChoice& w) {
  return json{{"ok", w.ok},
              {"first", w.first},
              {"last", w.last},
              {"t_start", num(w.t_start)},
              {"t_end", num(w.t_end)},
              {"length", num(w.length)},
              {"how", w.how},
              {"T_mean", num(w.T_mean)},
              {"T_error", num(w.T_error)},
              {"T_relative_std", num(w.T_relative_std)},
              {"T_reference", num(w.T_reference)},
              {"T_band", num(w.T_band)},
              {"smoothing_samples", w.smoothing},
              {"stationary", w.stationary},
              {"stationarity", w.stationarity}};
}

json theory_json(const TheoryState& t) {
  return json{
      {"ok", t.ok},
      {"error", t.error},
      {"state",
       "LinearizedHydrodynamics(n, T = window mean, alpha, a = the run's shear rate); "
       "eigenvalue_balance: the energy-balance state at the same T (a = shear_rate_balance)"},
      {"T", num(t.T)},
      {"shear_rate", num(t.shear_rate)},
      {"shear_rate_balance", num(t.shear_rate_balance)},
      {"T_balance", num(t.T_balance)},
      {"heating_imbalance", num(t.heating_imbalance)},
      {"heating_imbalance_relative", num(t.heating_imbalance_relative)},
      {"nu", num(t.nu)},
      {"collision_frequency", num(t.collision_frequency)},
      {"lag_first", num(t.lag_first)}};
}

json first_departure_json(const ModeAnalysis& a) {
  if (!a.first_departure) return nullptr;
  const ModeResult& mr = a.modes[a.first_departure->first];
  const GrowthComparison& g = mr.growth[a.first_departure->second];
  json j = growth_json(g);
  j["k"] = mr.k;
  // The heat (leading longitudinal) eigenvalue next to it, whatever the field.
  for (const auto& [name, lam] : mr.spectrum) {
    if (name == "heat") j["heat_eigenvalue"] = complex_json(lam);
  }
  return j;
}

}  // namespace

json to_json(const ModeAnalysis& a) {
  json j;
  j["name"] = a.name;
  j["dir"] = a.dir.string();
  j["N"] = a.N;
  j["box"] = a.box;
  j["density"] = a.density;
  j["alpha"] = a.alpha;
  j["shear_rate"] = a.shear_rate;
  j["stage"] = a.stage;
  j["stage_name"] = a.stage_name;
  j["samples"] = a.samples;
  j["grid_samples"] = a.grid_samples;
  j["dt"] = num(a.dt);
  j["resampled"] = a.resampled;
  j["sampling"] = a.sampling;
  j["window"] = window_json(a.window);
  j["theory"] = theory_json(a.theory);
  j["notes"] = a.notes;
  j["first_departure"] = first_departure_json(a);
  json modes = json::array();
  for (const ModeResult& mr : a.modes) {
    json m;
    m["m"] = mr.m;
    m["k"] = mr.k;
    m["correlations"] = mr.correlations;
    m["correlation_note"] = mr.correlation_note;
    json sp = json::array(), spb = json::array();
    for (const auto& [name, lam] : mr.spectrum)
      sp.push_back({{"branch", name}, {"re", num(lam.real())}, {"im", num(lam.imag())}});
    for (const auto& [name, lam] : mr.spectrum_balance)
      spb.push_back({{"branch", name}, {"re", num(lam.real())}, {"im", num(lam.imag())}});
    m["spectrum"] = sp;
    m["spectrum_balance"] = spb;
    m["transient"] = {{"lift_up_gain", num(mr.lift_up_gain)},
                      {"lift_up_time", num(mr.lift_up_time)},
                      {"bounded", mr.gain_bounded},
                      {"max_gain", mr.gain_bounded ? num(mr.max_gain) : json(nullptr)},
                      {"time_of_max", mr.gain_bounded ? num(mr.time_of_max) : json(nullptr)}};
    m["projector_condition"] = num(mr.projector_condition);
    json br = json::array();
    for (const BranchFit& b : mr.branches) br.push_back(branch_json(b));
    m["branches"] = br;
    m["shear_generator"] = generator_json(mr.shear_generator);
    m["longitudinal_generator"] = generator_json(mr.longitudinal_generator);
    m["lift_up_response"] = lift_up_json(mr.lift_up, true);
    json gr = json::array();
    for (const GrowthComparison& g : mr.growth) gr.push_back(growth_json(g));
    m["growth"] = gr;
    if (mr.correlations) {
      json ag = json::array();
      for (std::size_t q = 0; q < mr.agreement.size(); ++q) {
        const ElementAgreement& e = mr.agreement[q];
        ag.push_back({{"a", kFieldNames[e.a]},
                      {"b", kFieldNames[e.b]},
                      {"part", e.imaginary ? "im" : "re"},
                      {"rms_z", num(e.rms_z)},
                      {"rms_z_balance", num(mr.agreement_balance[q].rms_z)},
                      {"forbidden_rms_z", num(e.forbidden_rms_z)},
                      {"lags", e.lags}});
      }
      m["agreement"] = ag;
      json c;
      std::vector<double> lags;
      for (std::size_t l = 0; l < mr.C.n_lags; ++l) lags.push_back(mr.C.time(l));
      c["lags"] = lags;
      c["fields"] = std::vector<std::string>(kFieldNames, kFieldNames + NF);
      c["window_first"] = mr.C.first;
      c["window_last"] = mr.C.last;
      json el = json::array();
      for (int x = 0; x < NF; ++x) {
        for (int y = 0; y < NF; ++y) {
          std::vector<double> re, im, er, ei, pr, pi, pe, pbr, pbi;
          json p0r = json::array(), p0i = json::array();
          for (std::size_t l = 0; l < mr.C.n_lags; ++l) {
            const std::size_t i = mr.C.index(l, x, y);
            const bool anchored =
                mr.C.time(l) >= a.theory.lag_first - 1e-9 * a.dt && mr.predicted_t0[i] != cd(0, 0);
            p0r.push_back(anchored ? num(mr.predicted_t0[i].real()) : json(nullptr));
            p0i.push_back(anchored ? num(mr.predicted_t0[i].imag()) : json(nullptr));
            re.push_back(mr.C.value[i].real());
            im.push_back(mr.C.value[i].imag());
            er.push_back(mr.C.err_re[i]);
            ei.push_back(mr.C.err_im[i]);
            pr.push_back(mr.predicted[i].real());
            pi.push_back(mr.predicted[i].imag());
            pbr.push_back(mr.predicted_balance[i].real());
            pbi.push_back(mr.predicted_balance[i].imag());
            pe.push_back(mr.predicted_error[i]);
          }
          el.push_back({{"a", kFieldNames[x]},
                        {"b", kFieldNames[y]},
                        {"part", ((x == F_UZ) != (y == F_UZ)) ? "im" : "re"},
                        {"re", re},
                        {"im", im},
                        {"err_re", er},
                        {"err_im", ei},
                        {"theory_re", pr},
                        {"theory_im", pi},
                        {"theory_err", pe},
                        {"theory_balance_re", pbr},
                        {"theory_balance_im", pbi},
                        {"theory_t0_re", p0r},
                        {"theory_t0_im", p0i}});
        }
      }
      c["elements"] = el;
      m["correlation"] = c;
    }
    modes.push_back(m);
  }
  j["modes"] = modes;
  // Decimated raw series of the stage (at most ~3000 points) for the growth plots.
  {
    json ser;
    const std::size_t n = a.series_time.size();
    const std::size_t stride = std::max<std::size_t>(1, (n + 2999) / 3000);
    std::vector<double> t, T;
    for (std::size_t i = 0; i < n; i += stride) {
      t.push_back(a.series_time[i]);
      T.push_back(a.series_T[i]);
    }
    ser["stride"] = stride;
    ser["time"] = t;
    ser["T"] = T;
    json ms = json::array();
    for (std::size_t q = 0; q < a.series_amp.size(); ++q) {
      json e;
      e["m"] = a.modes[q].m;
      for (int f = 0; f < NF; ++f) {
        std::vector<double> amp, fl;
        for (std::size_t i = 0; i < n; i += stride) {
          amp.push_back(a.series_amp[q][i * NF + static_cast<std::size_t>(f)]);
          fl.push_back(a.series_floor[q][i * NF + static_cast<std::size_t>(f)]);
        }
        e[std::string("amp_") + kFieldNames[f]] = amp;
        e[std::string("floor_") + kFieldNames[f]] = fl;
      }
      ms.push_back(e);
    }
    ser["modes"] = ms;
    j["series"] = ser;
  }
  return j;
}

json modes_summary_json(const ModeAnalysis& a) {
  json j;
  j["window"] = window_json(a.window);
  j["theory"] = theory_json(a.theory);
  j["sampling"] = a.sampling;
  j["first_departure"] = first_departure_json(a);
  // The same restricted to k = 2 pi / L, and per m the first of the longitudinal fields
  // (n, T, u_z: the branch that carries the instability) with the heat eigenvalue next to it.
  j["first_departure_k1"] = nullptr;
  json lon = json::array();
  for (const ModeResult& mr : a.modes) {
    const GrowthComparison* first = nullptr;
    const GrowthComparison* first_l = nullptr;
    for (const GrowthComparison& g : mr.growth) {
      if (!g.departure) continue;
      if (!first || g.departure_time < first->departure_time) first = &g;
      if ((g.field == "n" || g.field == "T" || g.field == "uz") &&
          (!first_l || g.departure_time < first_l->departure_time)) {
        first_l = &g;
      }
    }
    cd heat(kNaN, kNaN), heat_b(kNaN, kNaN);
    for (const auto& [name, lam] : mr.spectrum) {
      if (name == "heat") heat = lam;
    }
    for (const auto& [name, lam] : mr.spectrum_balance) {
      if (name == "heat") heat_b = lam;
    }
    if (mr.m == 1 && first) {
      json f = growth_json(*first);
      f["k"] = mr.k;
      f["heat_eigenvalue"] = complex_json(heat);
      j["first_departure_k1"] = f;
    }
    json e;
    e["m"] = mr.m;
    e["k"] = mr.k;
    e["first"] = first_l ? growth_json(*first_l) : json(nullptr);
    e["heat_eigenvalue"] = complex_json(heat);
    e["heat_eigenvalue_balance"] = complex_json(heat_b);
    lon.push_back(e);
  }
  j["longitudinal"] = lon;
  json dep = json::array();
  for (const ModeResult& mr : a.modes) {
    for (const GrowthComparison& g : mr.growth) {
      if (g.departure) dep.push_back(growth_json(g));
    }
  }
  std::stable_sort(dep.begin(), dep.end(), [](const json& x, const json& y) {
    return x["departure_time"].get<double>() < y["departure_time"].get<double>();
  });
  j["departures"] = dep;
  json br = json::array();
  for (const ModeResult& mr : a.modes) {
    for (const BranchFit& b : mr.branches) {
      json e = branch_json(b);
      e.erase("method");
      e["m"] = mr.m;
      e["k"] = mr.k;
      br.push_back(e);
    }
  }
  j["branches"] = br;
  json gen = json::array();
  for (const ModeResult& mr : a.modes) {
    json e;
    e["m"] = mr.m;
    e["k"] = mr.k;
    e["shear_generator"] = generator_json(mr.shear_generator);
    e["lift_up_response"] = lift_up_json(mr.lift_up, false);
    gen.push_back(e);
  }
  j["shear"] = gen;
  j["notes"] = a.notes;
  return j;
}

json reproduce_modes_block(const fs::path& run_dir) {
  try {
    return modes_summary_json(analyse_modes(run_dir));
  } catch (const std::exception& e) {
    return json{{"error", e.what()}};
  }
}

std::string markdown_report(const ModeAnalysis& a, const std::vector<std::string>& plots) {
  std::ostringstream o;
  const WindowChoice& w = a.window;
  const TheoryState& t = a.theory;
  o << "# Hydrodynamic modes of " << (a.name.empty() ? "the run" : a.name) << "\n\n";
  o << "Mode-by-mode comparison of the run's Fourier modes along z with the linearised "
       "Navier-Stokes (Enskog) hydrodynamics of uniform shear; method in docs/modes.md.\n\n";
  o << "- run: `" << a.dir.string() << "`, stage " << a.stage
    << (a.stage_name.empty() ? "" : " (" + a.stage_name + ")") << "\n";
  o << "- N = " << a.N << ", L = " << fmt(a.box, "%.5g") << ", n = " << fmt(a.density, "%.4g")
    << ", alpha = " << fmt(a.alpha) << ", shear rate a = " << fmt(a.shear_rate, "%.6g") << "\n";
  o << "- samples: " << a.samples << "; " << a.sampling << "\n\n";
  o << "## Stationary window\n\n";
  if (w.ok) {
    o << "- t = " << fmt(w.t_start, "%.6g") << " to " << fmt(w.t_end, "%.6g") << " (length "
      << fmt(w.length, "%.6g") << ", " << (w.last - w.first) << " samples)\n";
  }
  o << "- how: " << w.how << "\n";
  o << "- T = " << pm(w.T_mean, w.T_error) << " (blocking error), relative std "
    << fmt(w.T_relative_std, "%.3g") << "\n";
  o << "- stationary: **" << (w.stationary ? "yes" : "NO") << "** — " << w.stationarity << "\n\n";
  o << "## Theory state\n\n";
  if (!t.ok) {
    o << "Theory not available: " << t.error << "\n\n";
  } else {
    o << "Evaluated at the run's density and alpha, the window's mean temperature T = " << fmt(t.T)
      << " and the run's imposed shear rate a = " << fmt(t.shear_rate, "%.6g")
      << " (LinearizedHydrodynamics(n, T, alpha, a)). nu = eta/n = " << fmt(t.nu)
      << ", Enskog collision frequency " << fmt(t.collision_frequency)
      << " per particle; fits skip lags below 3 mean free times, " << fmt(t.lag_first) << ".\n\n";
    if (a.alpha < 1.0) {
      o << "Distance from the theory's steady state: the Navier-Stokes energy balance at this T "
           "needs a = "
        << fmt(t.shear_rate_balance, "%.6g") << " (run: " << fmt(t.shear_rate, "%.6g")
        << "); for the run's a the theory's steady temperature is T = " << fmt(t.T_balance)
        << " (run: " << fmt(t.T) << ", ratio " << fmt(t.T / t.T_balance, "%.3f")
        << "). heating_imbalance = 2 eta a^2/(3n) - zeta0 T = " << fmt(t.heating_imbalance) << " = "
        << fmt(t.heating_imbalance_relative, "%.3f")
        << " zeta0 T. Eigenvalues are also listed at the energy-balance state at the same T "
           "(\"balance\").\n\n";
    } else {
      o << "Elastic (alpha = 1): no cooling; "
        << (a.shear_rate != 0 ? "with shear the state heats (heating_imbalance = " +
                                    fmt(t.heating_imbalance) + ") and is not steady"
                              : "equilibrium, steady")
        << ".\n\n";
    }
  }
  for (const std::string& n : a.notes) o << "> " << n << "\n\n";
  o << "Conventions: the simulation's amplitude is the coefficient of exp(-i k z); a theory "
       "eigenvalue lambda (perturbations exp(+i k z)) appears as exp((-gamma + i omega) t) with "
       "gamma = -Re lambda, omega = -Im lambda. Errors are delete-one-block jackknife errors "
       "over 20 blocks of time origins.\n\n";
  for (const ModeResult& mr : a.modes) {
    o << "## m = " << mr.m << ", k = " << fmt(mr.k, "%.5g") << "\n\n";
    if (!mr.spectrum.empty()) {
      o << "Theory spectrum (lambda): ";
      for (std::size_t i = 0; i < mr.spectrum.size(); ++i) {
        const cd l = mr.spectrum[i].second;
        o << (i ? "; " : "") << mr.spectrum[i].first << " " << fmt(l.real()) << " "
          << (l.imag() < 0 ? "- " : "+ ") << fmt(std::abs(l.imag())) << "i";
      }
      o << ". Transient gain: u_y -> u_x " << fmt(mr.lift_up_gain, "%.3g")
        << " at t = " << fmt(mr.lift_up_time, "%.3g") << "; largest of any perturbation "
        << (mr.gain_bounded ? fmt(mr.max_gain, "%.3g") + " at t = " + fmt(mr.time_of_max, "%.3g")
                            : std::string("unbounded (a mode grows)"))
        << ".\n\n";
    }
    if (!mr.correlation_note.empty()) o << "> " << mr.correlation_note << "\n\n";
    if (!mr.branches.empty()) {
      o << "| branch | measured gamma | theory gamma | ratio | measured omega | theory omega | "
           "balance-state lambda | lags | note |\n";
      o << "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |\n";
      for (const BranchFit& b : mr.branches) {
        const std::string ratio = b.ok && b.theory_gamma != 0
                                      ? fmt(b.gamma / b.theory_gamma, "%.3f") + " ± " +
                                            fmt(b.gamma_error / std::abs(b.theory_gamma), "%.2g")
                                      : "–";
        const std::string& note = b.note;
        const cd lb = b.eigenvalue_balance;
        o << "| " << b.branch << " | " << (b.ok ? pm(b.gamma, b.gamma_error) : "–") << " | "
          << fmt(b.theory_gamma) << " | " << ratio << " | "
          << (b.ok ? pm(b.omega, b.omega_error) : "–") << " | " << fmt(b.theory_omega) << " | "
          << fmt(lb.real()) << (lb.imag() < 0 ? " - " : " + ") << fmt(std::abs(lb.imag())) << "i | "
          << fmt(b.lag_first, "%.3g") << "–" << fmt(b.lag_last, "%.3g") << " | " << note << " |\n";
      }
      o << "\n";
    }
    for (const GeneratorEstimate* gp : {&mr.shear_generator, &mr.longitudinal_generator}) {
      const GeneratorEstimate& g = *gp;
      if (g.fields.empty()) continue;
      o << "Measured generator of the " << g.block << " block, K = log(C(t0 + t) C(t0)^-1) / t "
        << "with t0 = " << fmt(g.t0, "%.3g") << ", t = " << fmt(g.t, "%.3g")
        << " (simulation convention dA/dt = K A; theory: S conj(M) S^-1):";
      if (!g.ok) {
        o << " not available (" << g.note << ").\n\n";
        continue;
      }
      o << "\n\n| element | measured | theory |\n| --- | ---: | ---: |\n";
      const std::size_t d = g.fields.size();
      for (std::size_t i = 0; i < d * d; ++i) {
        const cd v = g.K[i], th_v = g.K_theory[i];
        o << "| K_" << kFieldNames[g.fields[i / d]] << "," << kFieldNames[g.fields[i % d]] << " | "
          << pm(v.real(), g.K_err_re[i]);
        if (g.block != "shear") o << " + i (" << pm(v.imag(), g.K_err_im[i]) << ")";
        o << " | " << fmt(th_v.real());
        if (g.block != "shear") o << " + i (" << fmt(th_v.imag()) << ")";
        o << " |\n";
      }
      o << "\nEigenvalues of K: ";
      for (std::size_t i = 0; i < g.eigenvalues.size(); ++i) {
        o << (i ? "; " : "") << g.eigen_label[i] << " "
          << pm(g.eigenvalues[i].real(), g.eig_err_re[i]) << " + i ("
          << pm(g.eigenvalues[i].imag(), g.eig_err_im[i]) << ") [theory "
          << fmt(g.eigenvalues_theory[i].real()) << " + i (" << fmt(g.eigenvalues_theory[i].imag())
          << ")]";
      }
      o << ".\n\n";
    }
    if (mr.lift_up.ok) {
      o << "Lift-up response R(t) = [C_xy(t) - C_xy(0) C_yy(t)/C_yy(0)] / C_yy(t) (theory -a t): "
           "slope over t = "
        << fmt(mr.lift_up.fit_first, "%.3g") << " to " << fmt(mr.lift_up.fit_last, "%.3g") << ": "
        << pm(mr.lift_up.slope, mr.lift_up.slope_error) << " (theory "
        << fmt(mr.lift_up.slope_theory) << ")\n\n";
    }
    if (mr.correlations) {
      o << "Correlation matrix against G(t) C(0) (run state / energy-balance state): rms of "
           "(measured - theory) / error over lags from "
        << fmt(a.theory.lag_first, "%.3g") << " to " << fmt(mr.C.time(mr.C.n_lags - 1), "%.3g")
        << " (symmetry-allowed part: Re, or Im where exactly one index is u_z; ~1 means "
           "agreement within the errors, which are correlated between lags, so read it as a "
           "guide):\n\n";
      o << "| | n | T | ux | uy | uz |\n| --- | ---: | ---: | ---: | ---: | ---: |\n";
      for (int x = 0; x < NF; ++x) {
        o << "| **" << kFieldNames[x] << "** |";
        for (int y = 0; y < NF; ++y) {
          o << " " << fmt(mr.agreement[x * NF + y].rms_z, "%.2f") << " / "
            << fmt(mr.agreement_balance[x * NF + y].rms_z, "%.2f") << " |";
        }
        o << "\n";
      }
      o << "\n";
    }
    o << "Growth (all samples of the stage): departure = first of 5 consecutive samples above 3 "
         "noise floors; rate = d ln|A|/dt from the departure to 25 % of the maximum of the first "
         "growth episode (which ends where the 5-sample smoothed amplitude falls below half its "
         "running maximum), cut at a plateau if the rise levels off (the running maximum of "
         "the smoothed ln|A| gains less than a quarter of the rise so far over a stretch as "
         "long as that rise, and the window goes on; mode_growth.hpp); the growth after a "
         "plateau is fitted separately (column 'after plateau').\n\n";
    o << "| field | departs at t | collisions | measured rate | fit | theory branch | theory Re "
         "lambda | balance Re lambda | lift-up gain (at t) | after plateau |\n";
    o << "| --- | ---: | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: |\n";
    for (const GrowthComparison& g : mr.growth) {
      o << "| " << g.field << " | " << (g.departure ? fmt(g.departure_time, "%.5g") : "–") << " | "
        << (g.departure ? fmt(g.departure_collisions, "%.4g") : "–") << " | "
        << (g.fit.ok ? pm(g.fit.rate, g.fit.rate_error, "%.3g") : "–") << " | "
        << (g.fit.ok ? "ok" : g.fit.reason) << " | " << g.theory_branch << " | "
        << fmt(g.theory_eigenvalue.real(), "%.3g") << " | "
        << fmt(g.theory_eigenvalue_balance.real(), "%.3g") << " | "
        << (g.field == "ux" ? fmt(g.lift_up_gain, "%.3g") + " (" + fmt(g.lift_up_time, "%.3g") + ")"
                            : "–")
        << " | "
        << (!g.fit.split
                ? std::string("–")
                : "plateau at t = " + fmt(g.plateau_time, "%.4g") + ", then " +
                      (g.fit.after_ok ? pm(g.fit.after_rate, g.fit.after_rate_error, "%.3g")
                                      : std::string("not fitted")))
        << " |\n";
    }
    o << "\n";
  }
  o << "## First departure from the noise floor\n\n";
  if (a.first_departure) {
    const ModeResult& mr = a.modes[a.first_departure->first];
    const GrowthComparison& g = mr.growth[a.first_departure->second];
    o << "**" << g.field << " at m = " << g.m << "** (k = " << fmt(mr.k, "%.4g")
      << ") leaves its floor first, at t = " << fmt(g.departure_time, "%.5g") << " ("
      << fmt(g.departure_collisions, "%.4g") << " collisions); measured rate "
      << (g.fit.ok ? pm(g.fit.rate, g.fit.rate_error, "%.3g")
                   : "– (" + std::string(g.fit.reason) + ")")
      << "; theory: " << g.theory_branch
      << " eigenvalue Re lambda = " << fmt(g.theory_eigenvalue.real(), "%.3g");
    for (const auto& [name, lam] : mr.spectrum) {
      if (name == "heat" && g.theory_branch != "heat")
        o << ", heat branch " << fmt(lam.real(), "%.3g");
    }
    o << ", transient u_y -> u_x gain " << fmt(g.lift_up_gain, "%.3g")
      << " at t = " << fmt(g.lift_up_time, "%.3g") << ", largest gain "
      << (g.gain_bounded ? fmt(g.max_gain, "%.3g") : std::string("unbounded")) << ".\n\n";
  } else {
    o << "No mode leaves its noise floor (3 floors for 5 consecutive samples).\n\n";
  }
  if (!plots.empty()) {
    o << "## Plots\n\n";
    for (const std::string& p : plots) o << "![" << p << "](" << p << ")\n\n";
  }
  return o.str();
}

}  // namespace granshear::analysis
