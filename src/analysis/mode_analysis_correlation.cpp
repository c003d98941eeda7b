// Step 4 of the mode analysis (mode_analysis.hpp), first half: the 5 x 5 correlation matrix of one
// mode over the window against the theory's G(t) C(0), at the run state and at the energy-balance
// state, and their agreement element by element.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "analysis/mode_analysis_internal.hpp"
#include "theory/mode_correlation.hpp"
#include "theory/propagator.hpp"

namespace granshear::analysis::detail {

namespace {

// rms of (measured - theory) / combined error over lags >= lag_first, on the part of C_ab the
// z -> -z symmetry allows (Re, or Im where exactly one of a, b is u_z); the other part against 0.
std::vector<ElementAgreement> agreement(const ModeResult& mr, const std::vector<cd>& pred,
                                        std::size_t lag_first) {
  std::vector<ElementAgreement> out;
  const std::size_t L = mr.C.n_lags;
  for (int a = 0; a < NF; ++a) {
    for (int b = 0; b < NF; ++b) {
      ElementAgreement ea;
      ea.a = a;
      ea.b = b;
      ea.imaginary = (a == F_UZ) != (b == F_UZ);
      double z2 = 0, f2 = 0;
      std::size_t cnt = 0;
      for (std::size_t l = lag_first; l < L; ++l) {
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
      out.push_back(ea);
    }
  }
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::size_t correlation_lag_count(const ModeContext& c, std::string& note) {
  const std::size_t len = c.window.last - c.window.first;
  const double dt = c.dt;
  // Decay times of the branches the sampling resolves.
  double tau_max = 0;
  std::vector<std::string> unresolved;
  for (th::Branch b : th::kAllBranches) {
    const cd lam = c.sp[b].eigenvalue;
    if (resolved_by_sampling(lam, dt)) {
      tau_max = std::max(tau_max, -1.0 / lam.real());
    } else if (lam.real() < 0) {
      unresolved.push_back(branch_label(b));
    }
  }
  const std::size_t lag_cap = len / (c.blocks + 1);
  std::size_t nl = static_cast<std::size_t>(std::ceil(kDecayTimesFitted * tau_max / dt)) + 1;
  if (tau_max == 0) nl = std::max<std::size_t>(8, lag_cap);
  nl = std::min(nl, lag_cap);
  nl = std::min(nl, kMaxLags);
  if (!unresolved.empty()) {
    note = "sampling interval dt = " + text_g(dt) + " too long to resolve branch(es) " +
           join(unresolved) + " (decay time < 2 dt or period < 4 dt). ";
  }
  if (nl < kMinFitPoints + 2) {
    note += "window too short for correlations (" + std::to_string(len) + " samples, at most " +
            std::to_string(lag_cap) + " lags)";
    return 0;
  }
  if (nl < static_cast<std::size_t>(std::ceil(kDecayTimesFitted * tau_max / dt))) {
    note += "lags capped at " + text_g(static_cast<double>(nl - 1) * dt) +
            " by the window (jackknife blocks must be longer than the longest lag; the slowest "
            "branch decays in " +
            text_g(tau_max) + "). ";
  }
  return nl;
}

void correlate_with_theory(const ModeContext& c, std::size_t lags, std::size_t lag_first,
                           ModeResult& mr) {
  ob::CorrelationOptions co;
  co.first = c.window.first;
  co.last = c.window.last;
  co.max_lag = lags - 1;
  mr.C = ob::time_correlation(c.A, NF, c.dt, co);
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
    const th::Matrix5c G = th::simulation_propagator(c.op, c.k, mr.C.time(l));
    const th::Matrix5c P = G * C0;
    const th::Matrix5c Pb = th::simulation_propagator(c.opb, c.k, mr.C.time(l)) * C0;
    for (int a = 0; a < NF; ++a) {
      for (int b = 0; b < NF; ++b) {
        double v = 0;
        for (int q = 0; q < NF; ++q) v += std::norm(G(a, q)) * V0(q, b);
        mr.predicted[mr.C.index(l, a, b)] = P(a, b);
        mr.predicted_balance[mr.C.index(l, a, b)] = Pb(a, b);
        mr.predicted_error[mr.C.index(l, a, b)] = std::sqrt(v);
      }
    }
  }
  mr.agreement = agreement(mr, mr.predicted, lag_first);
  mr.agreement_balance = agreement(mr, mr.predicted_balance, lag_first);
}

void anchored_prediction(const ModeContext& c, std::size_t lag_first, ModeResult& mr) {
  th::Matrix5c Ct0;
  for (int a = 0; a < NF; ++a) {
    for (int b = 0; b < NF; ++b) Ct0(a, b) = mr.C.value[mr.C.index(lag_first, a, b)];
  }
  mr.predicted_t0.assign(mr.C.value.size(), {0, 0});
  for (std::size_t l = lag_first; l < mr.C.n_lags; ++l) {
    const th::Matrix5c P =
        th::simulation_propagator(c.op, c.k, static_cast<double>(l - lag_first) * c.dt) * Ct0;
    for (int a = 0; a < NF; ++a) {
      for (int b = 0; b < NF; ++b) mr.predicted_t0[mr.C.index(l, a, b)] = P(a, b);
    }
  }
}

}  // namespace granshear::analysis::detail
