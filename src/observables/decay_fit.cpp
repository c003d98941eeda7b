#include "observables/decay_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace granshear::observables {

namespace {

using cd = std::complex<double>;

struct Problem {
  std::span<const double> t;
  std::span<const cd> C;
  std::vector<double> w_re, w_im;  // 1 / err
  DecayModel model;
  int n_amp() const { return model == DecayModel::complex_exponential ? 1 : 2; }

  cd basis(int j, double g, double w, double tt) const {
    const double om = j == 0 ? w : -w;
    return std::exp(cd{-g * tt, om * tt});
  }

  // Weighted design matrix (rows: re, im of each point; columns: u_j, v_j of B_j = u_j + i v_j)
  // and target; solves for the amplitudes and returns chi^2.
  double solve(double g, double w, Eigen::VectorXd* amps = nullptr) const {
    const int J = n_amp();
    const auto n = static_cast<Eigen::Index>(t.size());
    Eigen::MatrixXd X(2 * n, 2 * J);
    Eigen::VectorXd y(2 * n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      for (int j = 0; j < J; ++j) {
        const cd p = basis(j, g, w, t[ui]);
        X(2 * i, 2 * j) = w_re[ui] * p.real();
        X(2 * i, 2 * j + 1) = -w_re[ui] * p.imag();
        X(2 * i + 1, 2 * j) = w_im[ui] * p.imag();
        X(2 * i + 1, 2 * j + 1) = w_im[ui] * p.real();
      }
      y(2 * i) = w_re[ui] * C[ui].real();
      y(2 * i + 1) = w_im[ui] * C[ui].imag();
    }
    const Eigen::VectorXd b = X.colPivHouseholderQr().solve(y);
    if (amps) *amps = b;
    const double chi2 = (X * b - y).squaredNorm();
    return std::isfinite(chi2) ? chi2 : std::numeric_limits<double>::infinity();
  }
};

// Nelder-Mead on a function of two variables.
template <class F>
std::array<double, 2> nelder_mead(F f, std::array<double, 2> x0, std::array<double, 2> step) {
  std::array<std::array<double, 2>, 3> p{x0, {x0[0] + step[0], x0[1]}, {x0[0], x0[1] + step[1]}};
  std::array<double, 3> fv{f(p[0]), f(p[1]), f(p[2])};
  for (int it = 0; it < 2000; ++it) {
    std::array<int, 3> o{0, 1, 2};
    std::sort(o.begin(), o.end(), [&](int a, int b) { return fv[a] < fv[b]; });
    const int lo = o[0], mid = o[1], hi = o[2];
    const double spread = std::abs(fv[hi] - fv[lo]);
    const double size = std::max(std::abs(p[hi][0] - p[lo][0]) / (std::abs(step[0]) + 1e-300),
                                 std::abs(p[hi][1] - p[lo][1]) / (std::abs(step[1]) + 1e-300));
    if (spread <= 1e-14 * (std::abs(fv[lo]) + 1e-300) && size < 1e-9) break;
    if (size < 1e-12) break;
    const std::array<double, 2> c{0.5 * (p[lo][0] + p[mid][0]), 0.5 * (p[lo][1] + p[mid][1])};
    auto along = [&](double s) {
      return std::array<double, 2>{c[0] + s * (p[hi][0] - c[0]), c[1] + s * (p[hi][1] - c[1])};
    };
    const auto xr = along(-1.0);
    const double fr = f(xr);
    if (fr < fv[lo]) {
      const auto xe = along(-2.0);
      const double fe = f(xe);
      if (fe < fr) {
        p[hi] = xe, fv[hi] = fe;
      } else {
        p[hi] = xr, fv[hi] = fr;
      }
    } else if (fr < fv[mid]) {
      p[hi] = xr, fv[hi] = fr;
    } else {
      const auto xc = fr < fv[hi] ? along(-0.5) : along(0.5);
      const double fc = f(xc);
      if (fc < std::min(fr, fv[hi])) {
        p[hi] = xc, fv[hi] = fc;
      } else {
        for (int k : {mid, hi}) {
          p[k] = {0.5 * (p[k][0] + p[lo][0]), 0.5 * (p[k][1] + p[lo][1])};
          fv[k] = f(p[k]);
        }
      }
    }
  }
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (fv[k] < fv[best]) best = k;
  }
  return p[best];
}

// The fit; `start` (gamma, omega) skips the grid search (used for jackknife refits).
DecayFit fit_impl(std::span<const double> t, std::span<const cd> C, std::span<const double> err_re,
                  std::span<const double> err_im, DecayModel model,
                  const std::array<double, 2>* start) {
  DecayFit out;
  out.model = model;
  const std::size_t n = std::min(t.size(), C.size());
  out.n_points = n;
  Problem pr{t.first(n), C.first(n), std::vector<double>(n, 1.0), std::vector<double>(n, 1.0),
             model};
  const int J = pr.n_amp();
  const std::size_t n_par = 2 + 2 * static_cast<std::size_t>(J);
  if (2 * n <= n_par) return out;
  // Weights 1/err; non-positive errors (e.g. the exactly-zero imaginary part of a real
  // autocorrelation) take the smallest positive error of either part.
  double emin = std::numeric_limits<double>::infinity();
  for (auto e : {err_re, err_im}) {
    for (std::size_t i = 0; i < std::min(n, e.size()); ++i) {
      if (e[i] > 0) emin = std::min(emin, e[i]);
    }
  }
  auto weights = [n, emin](std::span<const double> e, std::vector<double>& w) {
    if (e.size() < n || !std::isfinite(emin)) return;
    for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (e[i] > 0 ? e[i] : emin);
  };
  weights(err_re, pr.w_re);
  weights(err_im, pr.w_im);

  double tmin = t[0], tmax = t[0], dtmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    tmin = std::min(tmin, t[i]);
    tmax = std::max(tmax, t[i]);
    if (i > 0 && t[i] != t[i - 1]) dtmin = std::min(dtmin, std::abs(t[i] - t[i - 1]));
  }
  const double span = tmax - tmin;
  if (!(span > 0) || !std::isfinite(dtmin)) return out;

  const double g_lo = 0.1 / span, g_hi = 10.0 / dtmin;
  const double wmax = std::numbers::pi / dtmin;
  double bg = 0, bw = 0;
  if (start) {
    bg = (*start)[0];
    bw = (*start)[1];
  } else {
    // Grid.
    std::vector<double> gs{0.0};
    for (int i = 0; i < 40; ++i) gs.push_back(g_lo * std::pow(g_hi / g_lo, i / 39.0));
    std::vector<double> ws;
    if (model == DecayModel::conjugate_pair) {
      for (int i = 0; i <= 64; ++i) ws.push_back(wmax * i / 64.0);
    } else {
      for (int i = -64; i <= 64; ++i) ws.push_back(wmax * i / 64.0);
    }
    double best = std::numeric_limits<double>::infinity();
    for (double g : gs) {
      for (double w : ws) {
        const double c = pr.solve(g, w);
        if (c < best) best = c, bg = g, bw = w;
      }
    }
  }
  const auto x = nelder_mead([&](const std::array<double, 2>& p) { return pr.solve(p[0], p[1]); },
                             {bg, bw}, {std::max(0.1 * std::abs(bg), 0.5 * g_lo), wmax / 128.0});
  double g = x[0], w = x[1];
  Eigen::VectorXd amps;
  out.chi2 = pr.solve(g, w, &amps);
  if (model == DecayModel::conjugate_pair && w < 0) {
    // The pair is symmetric under omega -> -omega with B+ <-> B-.
    w = -w;
    out.chi2 = pr.solve(g, w, &amps);
  }
  out.gamma = g;
  out.omega = w;
  out.amplitude = {amps(0), amps(1)};
  if (J == 2) out.amplitude_minus = {amps(2), amps(3)};
  const double dof = static_cast<double>(2 * n - n_par);
  out.chi2_reduced = out.chi2 / dof;

  // Jacobian of the weighted residuals in (gamma, omega, u_j, v_j).
  Eigen::MatrixXd Jm(2 * static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n_par));
  for (std::size_t i = 0; i < n; ++i) {
    cd model_val{0, 0}, d_omega{0, 0};
    const auto r = 2 * static_cast<Eigen::Index>(i);
    for (int j = 0; j < J; ++j) {
      const cd B{amps(2 * j), amps(2 * j + 1)};
      const cd p = pr.basis(j, g, w, t[i]);
      model_val += B * p;
      d_omega += (j == 0 ? 1.0 : -1.0) * cd{0, t[i]} * B * p;
      Jm(r, 2 + 2 * j) = pr.w_re[i] * p.real();
      Jm(r + 1, 2 + 2 * j) = pr.w_im[i] * p.imag();
      Jm(r, 3 + 2 * j) = -pr.w_re[i] * p.imag();
      Jm(r + 1, 3 + 2 * j) = pr.w_im[i] * p.real();
    }
    const cd d_gamma = -t[i] * model_val;
    Jm(r, 0) = pr.w_re[i] * d_gamma.real();
    Jm(r + 1, 0) = pr.w_im[i] * d_gamma.imag();
    Jm(r, 1) = pr.w_re[i] * d_omega.real();
    Jm(r + 1, 1) = pr.w_im[i] * d_omega.imag();
  }
  const Eigen::MatrixXd H = Jm.transpose() * Jm;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(H);
  const double scale = std::max(1.0, out.chi2_reduced);
  if (lu.isInvertible()) {
    const Eigen::MatrixXd cov = lu.inverse() * scale;
    out.gamma_error = std::sqrt(std::max(cov(0, 0), 0.0));
    out.omega_error = std::sqrt(std::max(cov(1, 1), 0.0));
  } else {
    // Degenerate (e.g. the pair at omega = 0): gamma from the 1 x 1 block, omega undetermined.
    out.gamma_error = H(0, 0) > 0 ? std::sqrt(scale / H(0, 0)) : 0.0;
    out.omega_error = std::numeric_limits<double>::infinity();
  }
  out.ok = std::isfinite(out.chi2);
  return out;
}

}  // namespace

DecayFit fit_decay(std::span<const double> t, std::span<const cd> C, std::span<const double> err_re,
                   std::span<const double> err_im, DecayModel model) {
  return fit_impl(t, C, err_re, err_im, model, nullptr);
}

DecayFit fit_decay(const TimeCorrelation& C, std::size_t a, std::size_t b, DecayModel model,
                   std::size_t lag_first, std::size_t lag_last) {
  lag_last = std::min(lag_last, C.n_lags);
  std::vector<double> t, er, ei;
  std::vector<cd> v;
  for (std::size_t l = lag_first; l < lag_last; ++l) {
    const std::size_t k = C.index(l, a, b);
    t.push_back(C.time(l));
    v.push_back(C.value[k]);
    er.push_back(C.err_re[k]);
    ei.push_back(C.err_im[k]);
  }
  return fit_decay(t, v, er, ei, model);
}

JackknifeDecayFit fit_decay_jackknife(std::span<const cd> samples, std::size_t n_components,
                                      double dt, std::size_t a, std::size_t b, DecayModel model,
                                      const CorrelationOptions& opt, std::size_t n_blocks,
                                      std::size_t lag_first) {
  JackknifeDecayFit out;
  const TimeCorrelation C = time_correlation(samples, n_components, dt, opt);
  out.fit = fit_decay(C, a, b, model, lag_first);
  if (!out.fit.ok || n_blocks < 2) return out;
  const std::size_t nc = n_components, first = C.first, last = C.last, nl = C.n_lags;
  const std::size_t len = last - first;
  if (len / n_blocks <= nl) return out;  // blocks must be longer than the longest lag
  std::vector<cd> mean(nc, {0.0, 0.0});
  if (opt.subtract_mean) {
    for (std::size_t t = first; t < last; ++t) {
      for (std::size_t c = 0; c < nc; ++c) mean[c] += samples[t * nc + c];
    }
    for (auto& m : mean) m /= static_cast<double>(len);
  }
  // Per-block sums of the products over the block's time origins.
  std::vector<cd> S(n_blocks * nl, {0.0, 0.0}), total(nl, {0.0, 0.0});
  std::vector<double> cnt(n_blocks * nl, 0.0), total_cnt(nl, 0.0);
  for (std::size_t j = 0; j < n_blocks; ++j) {
    const std::size_t t0 = first + j * len / n_blocks, t1 = first + (j + 1) * len / n_blocks;
    for (std::size_t l = 0; l < nl; ++l) {
      for (std::size_t t = t0; t < t1 && t + l < last; ++t) {
        S[j * nl + l] +=
            (samples[(t + l) * nc + a] - mean[a]) * std::conj(samples[t * nc + b] - mean[b]);
        cnt[j * nl + l] += 1;
      }
      total[l] += S[j * nl + l];
      total_cnt[l] += cnt[j * nl + l];
    }
  }
  std::vector<double> t, er, ei;
  for (std::size_t l = lag_first; l < nl; ++l) {
    t.push_back(C.time(l));
    er.push_back(C.err_re[C.index(l, a, b)]);
    ei.push_back(C.err_im[C.index(l, a, b)]);
  }
  std::vector<cd> v(t.size());
  std::vector<double> gj, wj;
  const std::array<double, 2> start{out.fit.gamma, out.fit.omega};
  for (std::size_t j = 0; j < n_blocks; ++j) {
    for (std::size_t l = lag_first; l < nl; ++l) {
      v[l - lag_first] = (total[l] - S[j * nl + l]) / (total_cnt[l] - cnt[j * nl + l]);
    }
    const DecayFit f = fit_impl(t, v, er, ei, model, &start);
    if (!f.ok) return out;
    gj.push_back(f.gamma);
    wj.push_back(f.omega);
  }
  auto jk = [n_blocks](const std::vector<double>& x) {
    double m = 0;
    for (double e : x) m += e;
    m /= static_cast<double>(x.size());
    double s2 = 0;
    for (double e : x) s2 += (e - m) * (e - m);
    return std::sqrt(s2 * static_cast<double>(n_blocks - 1) / static_cast<double>(n_blocks));
  };
  out.gamma_error = jk(gj);
  out.omega_error = jk(wj);
  out.n_blocks = n_blocks;
  out.ok = true;
  return out;
}

}  // namespace granshear::observables
