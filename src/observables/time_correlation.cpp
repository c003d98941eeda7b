#include "observables/time_correlation.hpp"

#include <algorithm>
#include <stdexcept>

#include "observables/blocking.hpp"

namespace granshear::observables {

TimeCorrelation time_correlation(std::span<const std::complex<double>> samples,
                                 std::size_t n_components, double dt,
                                 const CorrelationOptions& opt) {
  if (n_components == 0 || samples.size() % n_components != 0) {
    throw std::invalid_argument("time_correlation: samples are not a whole number of rows");
  }
  const std::size_t nc = n_components;
  const std::size_t nt = samples.size() / nc;
  const std::size_t first = opt.first, last = std::min(opt.last, nt);
  if (last <= first || last - first < 2) {
    throw std::invalid_argument("time_correlation: window shorter than 2 samples");
  }
  const std::size_t len = last - first;
  std::size_t nlag = opt.max_lag > 0 ? opt.max_lag + 1 : len / 4 + 1;
  nlag = std::min(nlag, len - 1);

  std::vector<std::complex<double>> mean(nc, {0.0, 0.0});
  if (opt.subtract_mean) {
    for (std::size_t t = first; t < last; ++t) {
      for (std::size_t a = 0; a < nc; ++a) mean[a] += samples[t * nc + a];
    }
    for (auto& m : mean) m /= static_cast<double>(len);
  }
  auto at = [&](std::size_t t, std::size_t a) { return samples[t * nc + a] - mean[a]; };

  TimeCorrelation C;
  C.n_components = nc;
  C.n_lags = nlag;
  C.dt = dt;
  C.first = first;
  C.last = last;
  const std::size_t total = nlag * nc * nc;
  C.value.assign(total, {0.0, 0.0});
  C.err_re.assign(total, 0.0);
  C.err_im.assign(total, 0.0);
  C.converged.assign(total, 0);
  C.n_origins.assign(nlag, 0);
  BlockingAccumulator re, im;
  for (std::size_t l = 0; l < nlag; ++l) {
    const std::size_t no = len - l;
    C.n_origins[l] = no;
    for (std::size_t a = 0; a < nc; ++a) {
      for (std::size_t b = 0; b < nc; ++b) {
        re.reset();
        im.reset();
        for (std::size_t t = first; t < first + no; ++t) {
          const std::complex<double> x = at(t + l, a) * std::conj(at(t, b));
          re.add(x.real());
          im.add(x.imag());
        }
        const BlockingResult rr = re.result(), ri = im.result();
        const std::size_t k = C.index(l, a, b);
        C.value[k] = {rr.mean, ri.mean};
        C.err_re[k] = rr.std_error;
        C.err_im[k] = ri.std_error;
        C.converged[k] = rr.converged && ri.converged;
      }
    }
  }
  return C;
}

}  // namespace granshear::observables
