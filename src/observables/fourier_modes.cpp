#include "observables/fourier_modes.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshear::observables {

const char* mode_field_name(ModeField f) {
  switch (f) {
    case ModeField::density:
      return "n";
    case ModeField::temperature:
      return "T";
    case ModeField::ux:
      return "ux";
    case ModeField::uy:
      return "uy";
    case ModeField::uz:
      return "uz";
  }
  return "?";
}

double density_mode_floor(std::size_t N) {
  return 2.0 / std::sqrt(static_cast<double>(N));
}
double velocity_mode_floor(double T, std::size_t N) {
  return 2.0 * std::sqrt(T / static_cast<double>(N));
}
double temperature_mode_floor(double T, std::size_t N, int dimension) {
  // |V|^2 / d of a Maxwellian in d dimensions has variance 2 T^2 / d.
  const double d = dimension == 2 ? 2.0 : 3.0;
  return 2.0 * std::sqrt(2.0 / d) * T / std::sqrt(static_cast<double>(N));
}

FourierModes::FourierModes(std::vector<int> m_list, ModeAxis axis, int dimension)
    : m_(std::move(m_list)), axis_(axis), dimension_(dimension) {
  if (dimension != 2 && dimension != 3) {
    throw std::invalid_argument("FourierModes: dimension must be 2 or 3");
  }
  if (m_.empty()) throw std::invalid_argument("FourierModes: empty list of mode numbers");
  for (int m : m_) {
    if (m <= 0) throw std::invalid_argument("FourierModes: mode numbers must be positive");
  }
  modes_.resize(m_.size());
  acc_.resize(m_.size());
}

const std::vector<ModeSet>& FourierModes::measure(const Snapshot& s) {
  return measure(one_piece(s));
}

const std::vector<ModeSet>& FourierModes::measure(const SnapshotPieces& each) {
  std::size_t n = 0;
  const std::size_t nm = m_.size();
  for (auto& a : acc_) a.fill({0.0, 0.0});
  double sq = 0;
  double k1 = 0;
  const bool along_y = axis_ == ModeAxis::y;
  const double dof = dimension_ == 2 ? 2.0 : 3.0;
  // Mixtures (Snapshot::mass given): the momentum and kinetic-energy fields m_j V_j, m_j |V_j|^2
  // / d, normalised by the total mass M instead of N (header).
  bool weighted = false;
  double total_mass = 0;
  each([&](const Snapshot& s) {
    n += s.size();
    k1 = 2.0 * std::numbers::pi / s.L;
    weighted = !s.mass.empty();
    for (std::size_t j = 0; j < s.size(); ++j) {
      Vec3 V = s.peculiar(j);
      double e = norm2(V) / dof;
      if (weighted) {
        const double m = s.mass[j];
        V *= m;
        e *= m;
        total_mass += m;
      }
      sq += e;
      const double x = along_y ? s.r[j].y : s.r[j].z;
      for (std::size_t q = 0; q < nm; ++q) {
        const double ph = k1 * m_[q] * x;
        const std::complex<double> w{std::cos(ph), std::sin(ph)};
        auto& a = acc_[q];
        a[0] += w;
        a[1] += e * w;
        a[2] += V.x * w;
        a[3] += V.y * w;
        a[4] += V.z * w;
      }
    }
  });
  const double nd = static_cast<double>(n);
  const double Tbar = n > 0 ? sq / nd : 0.0;
  const double scale = n > 0 ? 2.0 / nd : 0.0;
  // Velocity fields of a mixture: (2 / M) sum m_j V_j e^{ikz}, whose noise floor is
  // 2 sqrt(T / M) (E|sum m V e^{ikz}|^2 = M T).
  const double vscale = weighted && total_mass > 0 ? 2.0 / total_mass : scale;
  for (std::size_t q = 0; q < nm; ++q) {
    ModeSet& ms = modes_[q];
    const auto& a = acc_[q];
    ms.m = m_[q];
    ms.k = k1 * m_[q];
    ms.Tbar = Tbar;
    auto set = [&](ModeField f, std::complex<double> v, double floor) {
      const bool velocity = f == ModeField::ux || f == ModeField::uy || f == ModeField::uz;
      ms.field[static_cast<int>(f)] = ModeAmplitude{(velocity ? vscale : scale) * v, floor};
    };
    const double fv = n == 0                       ? 0.0
                      : weighted && total_mass > 0 ? 2.0 * std::sqrt(Tbar / total_mass)
                                                   : velocity_mode_floor(Tbar, n);
    set(ModeField::density, a[0], n > 0 ? density_mode_floor(n) : 0.0);
    set(ModeField::temperature, a[1] - Tbar * a[0],
        n > 0 ? temperature_mode_floor(Tbar, n, dimension_) : 0.0);
    set(ModeField::ux, a[2], fv);
    set(ModeField::uy, a[3], fv);
    set(ModeField::uz, a[4], fv);
  }
  return modes_;
}

}  // namespace granshear::observables
