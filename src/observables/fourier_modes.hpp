#pragma once
// Fourier modes along z (the direction perpendicular to flow and gradient) at k_m = 2 pi m / L,
// or along y (the gradient direction; k = (0, k_m, 0) is also left unchanged by the shear,
// docs/theory.md section 3b): the same definitions with y_j in place of z_j.
//
// Definition (the same for every field f, sum over particles j):
//   A_f(k) = (2 / N) sum_j f_j exp(i k z_j)
// normalised so that a field f(z) = mean + A cos(k z + phi) sampled by uniformly spread particles
// gives A_f = A exp(-i phi): |A_f| = A, arg A_f = -phi. (exp(+i k z) is the convention of this
// project's output; it is the coefficient of exp(-i k z). A theory written for perturbations
// proportional to exp(+i k z) evolves the complex conjugate: compare with conj(theory).)
// Fields, with V_j the peculiar velocity v_j - a y_j x_hat:
//   density      f_j = 1                       n(z) relative to the mean density
//   ux, uy, uz   f_j = V_j,a                   momentum density / mean density (= u at linear
//   order) temperature  f_j = |V_j|^2 / 3 - Tbar      Tbar = sum_j |V_j|^2 / (3 N), so the k = 0
//   part is
//                                              exactly zero and, at linear order,
//                                              (n0 + dn)(T0 + dT) - (n0 + dn) T0 = n0 dT: the
//                                              density contribution is removed and A_T = dT_k.
// Mixtures (Snapshot::mass given, docs/mixtures.md): the velocity fields are momenta,
//   A_ua = (2 / M) sum_j m_j V_j,a exp(i k z_j)      M = sum_j m_j (the flow velocity's mode),
// the temperature field f_j = m_j |V_j|^2 / 3 - Tbar with Tbar = sum_j m_j |V_j|^2 / (3 N), and
// the velocity floor 2 sqrt(T / M); the density field counts grains as above.
// Noise floors: for N independent particles, uniform in z, Maxwellian at temperature T, the
// rms amplitude sqrt(E|A|^2) is
//   velocity    2 sqrt(T / N)               (E|sum V e^{ikz}|^2 = N T)
//   density     2 / sqrt(N)                 (E|sum e^{ikz}|^2 = N)
//   temperature 2 sqrt(2/3) T / sqrt(N)     (Var(|V|^2/3) = (1/9) 2 * 3 T^2 = (2/3) T^2)
// |A| of pure noise is then Rayleigh distributed with that rms: mean |A| = (sqrt(pi)/2) rms,
// P(|A| > F rms) = exp(-F^2). For a liquid the density floor is sqrt(S(k)) times the ideal one
// (S(k -> 0) ~ 0.36 at n = 0.25), so the ideal value used here is conservative (high).
#include <array>
#include <complex>
#include <cstddef>
#include <vector>

#include "core/snapshot.hpp"

namespace granshear::observables {

enum class ModeAxis : int { y = 1, z = 2 };

enum class ModeField : int { density = 0, temperature = 1, ux = 2, uy = 3, uz = 4 };
inline constexpr int kNumModeFields = 5;
const char* mode_field_name(ModeField f);  // "n", "T", "ux", "uy", "uz"

double density_mode_floor(std::size_t N);
double velocity_mode_floor(double T, std::size_t N);
double temperature_mode_floor(double T, std::size_t N, int dimension = 3);

struct ModeAmplitude {
  std::complex<double> value;
  double floor = 0;
  double re() const { return value.real(); }
  double im() const { return value.imag(); }
  double amplitude() const { return std::abs(value); }
  double phase() const { return std::arg(value); }  // = -phi of mean + A cos(kz + phi)
};

struct ModeSet {
  int m = 0;
  double k = 0;     // 2 pi m / L
  double Tbar = 0;  // sum |V|^2 / (3 N), the temperature used in the floors
  std::array<ModeAmplitude, kNumModeFields> field;
  const ModeAmplitude& operator[](ModeField f) const { return field[static_cast<int>(f)]; }
};

class FourierModes {
 public:
  // m_list: positive integers (e.g. {1, 2, 3}); throws std::invalid_argument otherwise.
  // dimension 2 (hard disks): the energy field is |V|^2 / 2 and Tbar sum |V|^2 / (2 N).
  explicit FourierModes(std::vector<int> m_list, ModeAxis axis = ModeAxis::z, int dimension = 3);
  // One pass over the particles; no allocation. Results in the order of m_list.
  const std::vector<ModeSet>& measure(const Snapshot& s);
  // The same from a snapshot in pieces (the same values bit for bit).
  const std::vector<ModeSet>& measure(const SnapshotPieces& each);
  const std::vector<ModeSet>& modes() const { return modes_; }
  const std::vector<int>& m_list() const { return m_; }
  ModeAxis axis() const { return axis_; }

 private:
  std::vector<int> m_;
  ModeAxis axis_;
  int dimension_ = 3;
  std::vector<ModeSet> modes_;
  // Per m: sums of e^{ikz}, |V|^2/3 e^{ikz}, V_a e^{ikz}.
  std::vector<std::array<std::complex<double>, kNumModeFields>> acc_;
};

}  // namespace granshear::observables
