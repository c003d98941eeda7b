// Step 4 of the mode analysis (mode_analysis.hpp): the fits per branch, the measured generators
// of the shear and longitudinal blocks and the lift-up response, each with delete-one-block
// jackknife errors over blocks of time origins.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unsupported/Eigen/MatrixFunctions>

#include "analysis/mode_analysis_internal.hpp"
#include "observables/decay_fit.hpp"
#include "theory/mode_correlation.hpp"
#include "theory/propagator.hpp"

namespace granshear::analysis::detail {

namespace {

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

// The end of a fit range: `times` decay times tau, capped by the lags of the correlation matrix.
std::size_t fit_end(double tau, double times, double dt, std::size_t lags) {
  const auto hi = static_cast<std::size_t>(std::ceil(times * tau / dt));
  return std::min(hi, lags - 1);
}

std::string why_not_fitted(cd lambda, double dt, std::size_t lag_lo, std::size_t hi) {
  if (!resolved_by_sampling(lambda, dt)) {
    return "not resolved by the sampling (decay time < 2 dt or period < 4 dt)";
  }
  return "too few lags between t0 = " + text_g(lag_lo * dt) + " and the end of the fit range " +
         text_g(hi * dt) + " (at least " + std::to_string(kMinFitPoints) +
         " needed): the branch decays within the kinetic time or the window caps the lags";
}

std::string lag_range(double dt, std::size_t lag_lo, std::size_t hi) {
  return "lags " + text_g(lag_lo * dt) + " to " + text_g(hi * dt);
}

// Autocorrelation of the series x (one component) fitted by `model` over lags [lag_lo, hi].
void fit_autocorrelation(const ModeContext& c, const std::vector<cd>& x, ob::DecayModel model,
                         std::size_t lag_lo, std::size_t hi, BranchFit& bf) {
  ob::CorrelationOptions o;
  o.first = c.window.first;
  o.last = c.window.last;
  o.max_lag = hi;
  fill_fit(bf, ob::fit_decay_jackknife(x, 1, c.dt, 0, 0, model, o, c.blocks, lag_lo), c.dt, lag_lo,
           hi);
}

// Shear: exponential fits of C_uy,uy, and of C_ux,ux when a = 0 (under shear C_ux,ux is
// e^{-nu k^2 t} (C_xx(0) - a t C_yx(0)), not one exponential: see the generator).
BranchFit fit_shear(const ModeContext& c, int f, std::size_t lag_lo, std::size_t lags) {
  BranchFit bf;
  const th::Branch b = f == F_UY ? th::Branch::shear_y : th::Branch::shear_x;
  bf.branch = branch_label(b);
  bf.eigenvalue = c.sp[b].eigenvalue;
  bf.eigenvalue_balance = c.spb[b].eigenvalue;
  bf.theory_gamma = -bf.eigenvalue.real();
  bf.theory_omega = 0;
  bf.resolved = resolved_by_sampling(bf.eigenvalue, c.dt);
  const std::size_t hi = fit_end(-1.0 / bf.eigenvalue.real(), kExpDecayTimes, c.dt, lags);
  bf.method = std::string("C_") + kFieldNames[f] + "," + kFieldNames[f] +
              "(t) = B exp((-gamma + i omega) t), " + lag_range(c.dt, lag_lo, hi);
  if (bf.resolved && hi >= lag_lo + kMinFitPoints) {
    fit_autocorrelation(c, components(c.A, c.rows, {f}), ob::DecayModel::complex_exponential,
                        lag_lo, hi, bf);
  } else {
    bf.note = why_not_fitted(bf.eigenvalue, c.dt, lag_lo, hi);
  }
  return bf;
}

// Sound: C_uz,uz as a damped oscillation.
BranchFit fit_sound(const ModeContext& c, std::size_t lag_lo, std::size_t lags) {
  BranchFit bf;
  bf.branch = "sound";
  bf.eigenvalue = c.sp[th::Branch::sound_plus].eigenvalue;
  bf.eigenvalue_balance = c.spb[th::Branch::sound_plus].eigenvalue;
  bf.theory_gamma = -bf.eigenvalue.real();
  bf.theory_omega = std::abs(bf.eigenvalue.imag());
  bf.resolved = resolved_by_sampling(bf.eigenvalue, c.dt);
  const double tau = bf.eigenvalue.real() < 0 ? -1.0 / bf.eigenvalue.real() : 0;
  const double period = bf.theory_omega > 0 ? 2 * std::numbers::pi / bf.theory_omega : 0;
  const std::size_t hi = fit_end(std::max(tau, 0.5 * period), kPairDecayTimes, c.dt, lags);
  bf.method = "C_uz,uz(t) = e^{-gamma t}(B+ e^{i omega t} + B- e^{-i omega t}), " +
              lag_range(c.dt, lag_lo, hi);
  if (bf.theory_omega == 0) {
    bf.note = "theory: the sound pair is overdamped (two real roots) at this k";
  }
  if (bf.resolved && hi >= lag_lo + kMinFitPoints) {
    fit_autocorrelation(c, components(c.A, c.rows, {F_UZ}), ob::DecayModel::conjugate_pair, lag_lo,
                        hi, bf);
  } else {
    if (!bf.note.empty()) bf.note += "; ";
    bf.note += why_not_fitted(bf.eigenvalue, c.dt, lag_lo, hi);
  }
  return bf;
}

// Heat, sound+, sound-: the amplitudes projected on the left eigenvectors of the (n, T, u_z)
// block, each autocorrelation fitted by one complex exponential. The run state's eigenvectors,
// unless one of its longitudinal roots grows (the run state is not steady in the theory): then
// the energy-balance state's.
void fit_projections(const ModeContext& c, std::size_t lag_lo, std::size_t lags, ModeResult& mr) {
  const bool run_grows = leading_longitudinal(c.sp).second.real() >= 0;
  const bool use_balance = run_grows && leading_longitudinal(c.spb).second.real() < 0;
  const th::Spectrum& spp = use_balance ? c.spb : c.sp;
  const auto P = th::longitudinal_projectors(use_balance ? c.opb : c.op, c.k);
  mr.projector_condition = P[0].condition;
  for (const auto& pj : P) {
    BranchFit bf;
    bf.branch = branch_label(pj.branch);
    bf.eigenvalue = c.sp[pj.branch].eigenvalue;
    bf.eigenvalue_balance = c.spb[pj.branch].eigenvalue;
    const cd lam = spp[pj.branch].eigenvalue;  // the state projected on
    bf.theory_gamma = -lam.real();
    bf.theory_omega = -lam.imag();
    bf.resolved = resolved_by_sampling(lam, c.dt);
    const double tau = lam.real() < 0 ? -1.0 / lam.real() : 1e300;
    const std::size_t hi = fit_end(tau, kExpDecayTimes, c.dt, lags);
    bf.method = std::string(
                    "projection p = l . (A_n, A_T, A_uz) on the left "
                    "eigenvector of the ") +
                (use_balance ? "ENERGY-BALANCE state (the run state's heat mode grows; "
                               "theory gamma, omega are the balance state's)"
                             : "run state") +
                "; <p(t) p(0)*> = B exp((-gamma + i omega) t), " + lag_range(c.dt, lag_lo, hi);
    if (!pj.valid) {
      bf.note = "eigenvectors nearly parallel (exceptional point; condition " +
                text_g(pj.condition, 3) + "): no projection";
    } else if (lam.real() >= 0) {
      bf.resolved = false;
      bf.note = "theory: growing at this k; a stationary autocorrelation cannot follow it";
    } else if (bf.resolved && hi >= lag_lo + kMinFitPoints) {
      std::vector<cd> x(c.rows);
      for (std::size_t i = 0; i < c.rows; ++i) {
        cd v = 0;
        for (int q = 0; q < 3; ++q) {
          v += pj.left(q) * c.A[i * NF + static_cast<std::size_t>(th::kLongitudinalFields[q])];
        }
        x[i] = v;
      }
      fit_autocorrelation(c, x, ob::DecayModel::complex_exponential, lag_lo, hi, bf);
    } else {
      bf.note = why_not_fitted(lam, c.dt, lag_lo, hi);
    }
    mr.branches.push_back(bf);
  }
}

}  // namespace

void fit_branches(const ModeContext& c, std::size_t lag_first, ModeResult& mr) {
  const std::size_t lags = mr.C.n_lags;
  for (const int f : {F_UY, F_UX}) {
    if (f == F_UX && c.shear_rate != 0.0) continue;
    mr.branches.push_back(fit_shear(c, f, lag_first, lags));
  }
  mr.branches.push_back(fit_sound(c, lag_first, lags));
  fit_projections(c, lag_first, lags, mr);
}

void measure_generators(const ModeContext& c, std::size_t lag_first, ModeResult& mr) {
  const th::Matrix5c Ms = th::simulation_operator(c.op, c.k);
  // Shear block over half the shear relaxation time; longitudinal block over half the time of
  // its fastest branch.
  const double tau_s = 1.0 / (c.theory.nu * c.k * c.k);
  const std::size_t ls =
      std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(0.5 * tau_s / c.dt)));
  mr.shear_generator =
      measure_generator(c.A, c.rows, c.window, c.blocks, c.dt, {F_UX, F_UY}, lag_first, ls, Ms,
                        {{"shear (slower)", c.sp[th::Branch::shear_x].eigenvalue},
                         {"shear (faster)", c.sp[th::Branch::shear_y].eigenvalue}},
                        true);
  mr.shear_generator.block = "shear";
  double fastest = 0;
  for (th::Branch b : {th::Branch::heat, th::Branch::sound_plus, th::Branch::sound_minus}) {
    fastest = std::max(fastest, std::abs(c.sp[b].eigenvalue));
  }
  const std::size_t ll =
      std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(0.5 / fastest / c.dt)));
  mr.longitudinal_generator =
      measure_generator(c.A, c.rows, c.window, c.blocks, c.dt, {F_N, F_T, F_UZ}, lag_first, ll, Ms,
                        {{"heat", std::conj(c.sp[th::Branch::heat].eigenvalue)},
                         {"sound+", std::conj(c.sp[th::Branch::sound_plus].eigenvalue)},
                         {"sound-", std::conj(c.sp[th::Branch::sound_minus].eigenvalue)}},
                        false);
  mr.longitudinal_generator.block = "longitudinal";
  mr.lift_up = lift_up_response(c.A, c.rows, c.window, c.blocks, c.dt, mr.C.n_lags, lag_first,
                                static_cast<std::size_t>(std::ceil(tau_s / c.dt)), c.shear_rate);
}

}  // namespace granshear::analysis::detail
