#include "theory/spectrum.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace granshear::theory {
namespace {

Vector5c normalized(const Vector5c& v, const Eigen::Matrix<double, 5, 1>& scales) {
  const double norm = v.cwiseQuotient(scales.cast<Complex>()).norm();
  return v / norm;
}

}  // namespace

std::string_view branch_name(Branch b) {
  switch (b) {
    case Branch::shear_x:
      return "shear_x";
    case Branch::shear_y:
      return "shear_y";
    case Branch::sound_plus:
      return "sound+";
    case Branch::sound_minus:
      return "sound-";
    case Branch::heat:
      return "heat";
  }
  return "?";
}

double Spectrum::growth_rate() const {
  double g = -std::numeric_limits<double>::infinity();
  for (const Mode& m : modes) g = std::max(g, m.eigenvalue.real());
  return g;
}

Eigen::Matrix<double, 5, 1> thermal_scales(const LinearizedHydrodynamics& op) {
  const double u = std::sqrt(op.temperature());
  Eigen::Matrix<double, 5, 1> s;
  s << op.density(), op.temperature(), u, u, u;
  return s;
}

Spectrum spectrum(const LinearizedHydrodynamics& op, double k) {
  const Eigen::Matrix<double, 5, 1> scales = thermal_scales(op);
  const double u = std::sqrt(op.temperature());
  Spectrum s;
  s.k = k;

  // Shear block: exact. Eigenvector along u_x; u_y is its Jordan partner when a != 0.
  const double shear = 0.0 - op.kinematic_viscosity() * k * k;  // 0.0 - : no -0 at k = 0
  Mode& mx = s.modes[static_cast<std::size_t>(Branch::shear_x)];
  mx.branch = Branch::shear_x;
  mx.eigenvalue = shear;
  mx.vector = Vector5c::Zero();
  mx.vector(index(Field::ux)) = u;
  Mode& my = s.modes[static_cast<std::size_t>(Branch::shear_y)];
  my.branch = Branch::shear_y;
  my.eigenvalue = shear;
  my.vector = Vector5c::Zero();
  my.vector(index(Field::uy)) = u;
  my.generalized = op.shear_rate() != 0.0;
  my.chain = -op.shear_rate();

  // Longitudinal block, real in (dn, dT, v = i du_z).
  Eigen::EigenSolver<Eigen::Matrix3d> es(op.longitudinal_block(k), true);
  std::array<Complex, 3> lam;
  std::array<Vector5c, 3> vec;
  for (int j = 0; j < 3; ++j) {
    lam[j] = es.eigenvalues()(j);
    const Eigen::Vector3cd w = es.eigenvectors().col(j);
    Vector5c v = Vector5c::Zero();
    v(index(Field::density)) = w(0);
    v(index(Field::temperature)) = w(1);
    v(index(Field::uz)) = Complex(0.0, -1.0) * w(2);  // du_z = -i v
    vec[j] = normalized(v, scales);
  }
  // Real roots have an exactly zero imaginary part in Eigen's real Schur form.
  std::array<int, 3> order = {0, 1, 2};
  std::array<int, 3> real_roots{};
  int n_real = 0;
  for (int j = 0; j < 3; ++j) {
    if (lam[j].imag() == 0.0) real_roots[n_real++] = j;
  }
  if (n_real != 1) {  // three real roots
    std::sort(order.begin(), order.end(),
              [&](int p, int q) { return lam[p].real() > lam[q].real(); });
  } else {
    // One real root (heat) and a conjugate pair (sound+ has Im > 0).
    const int h = real_roots[0];
    int pplus = -1, pminus = -1;
    for (int j = 0; j < 3; ++j) {
      if (j == h) continue;
      if (lam[j].imag() > 0.0) {
        pplus = j;
      } else {
        pminus = j;
      }
    }
    order = {h, pplus, pminus};
  }
  const std::array<Branch, 3> branches = {Branch::heat, Branch::sound_plus, Branch::sound_minus};
  for (int j = 0; j < 3; ++j) {
    Mode& m = s.modes[static_cast<std::size_t>(branches[j])];
    m.branch = branches[j];
    m.eigenvalue = lam[order[j]];
    m.vector = vec[order[j]];
    m.generalized = false;
    m.chain = 0.0;
  }
  return s;
}

std::string describe(const Mode& mode, const LinearizedHydrodynamics& op) {
  const double re = mode.eigenvalue.real();
  const double im = mode.eigenvalue.imag();
  std::ostringstream out;
  out.precision(4);
  switch (mode.branch) {
    case Branch::shear_x:
      out << "transverse u_x(z) wave (flow direction), decays at nu k^2";
      return out.str();
    case Branch::shear_y:
      out << "transverse u_y(z) wave (gradient direction), decays at nu k^2";
      if (mode.generalized) out << "; drives u_x through -a u_y (Jordan partner, lift-up)";
      return out.str();
    default:
      break;
  }
  const Eigen::Matrix<double, 5, 1> s = thermal_scales(op);
  const double wn = std::abs(mode.vector(index(Field::density))) / s(0);
  const double wT = std::abs(mode.vector(index(Field::temperature))) / s(1);
  const double wz = std::abs(mode.vector(index(Field::uz))) / s(4);
  const char* dominant = (wn >= wT && wn >= wz) ? "density" : (wT >= wz ? "temperature" : "u_z");
  if (im != 0.0) {
    out << "propagating sound, frequency " << std::abs(im) << ", ";
  } else if (mode.branch == Branch::heat) {
    out << "heat/clustering mode (real), ";
  } else {
    out << "overdamped longitudinal mode (real), ";
  }
  out << (re > 0.0 ? "GROWING at " : "decaying at ") << std::abs(re) << "; mostly " << dominant
      << " (|dn/n| : |dT/T| : |du_z|/sqrt(T) = " << wn << " : " << wT << " : " << wz << ")";
  return out.str();
}

}  // namespace granshear::theory
