#include "theory/report.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <stdexcept>
#include <string>

#include "io/number_format.hpp"

namespace granshear::theory {
namespace {

std::ofstream open_csv(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  return out;
}

// Every number of the CSVs: round-trip precision (io/number_format.hpp, "%.17g", integers as
// integers); an empty field for a non-finite value, "inf" where infinity has a meaning.
std::string csv_number(double x) {
  if (std::isnan(x)) return "";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return io::format_g17(x);
}

void check_written(const std::ofstream& out, const std::filesystem::path& file) {
  if (!out) throw std::runtime_error("error writing " + file.string());
}

}  // namespace

nlohmann::ordered_json json_number(double x) {
  if (!std::isfinite(x)) return nullptr;
  return x;
}

nlohmann::ordered_json to_json(const Coefficients& c) {
  return {{"chi", c.chi}, {"cstar", c.cstar}, {"p", c.p},
          {"eta", c.eta}, {"gamma", c.gamma}, {"kappa", c.kappa},
          {"mu", c.mu},   {"zeta0", c.zeta0}, {"zeta_U", c.zeta_U}};
}

nlohmann::ordered_json eigenvalues_json(const Spectrum& s) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Mode& m : s.modes) {
    list.push_back({{"re", m.eigenvalue.real()},
                    {"im", m.eigenvalue.imag()},
                    {"branch", std::string(branch_name(m.branch))}});
  }
  return list;
}

nlohmann::ordered_json to_json(const TransientGain& g) {
  return {{"k", g.k},
          {"bounded", g.bounded},
          {"max_gain", json_number(g.max_gain)},
          {"time_of_max", json_number(g.time_of_max)},
          {"lift_up_gain", json_number(g.lift_up_gain)},
          {"lift_up_time", json_number(g.lift_up_time)}};
}

nlohmann::ordered_json theory_json(const StabilitySummary& s, const Coefficients& coefficients,
                                   const Spectrum& at_box, const TransientGain& transient) {
  nlohmann::ordered_json j;
  j["density"] = s.density;
  j["alpha"] = s.alpha;
  j["temperature"] = s.temperature;
  // An integer count is written as an integer (13500, not 13500.0).
  j["particles"] = std::floor(s.particles) == s.particles && std::abs(s.particles) < 9.0e15
                       ? nlohmann::ordered_json(static_cast<std::int64_t>(s.particles))
                       : nlohmann::ordered_json(s.particles);
  j["box_length"] = s.box_length;
  j["k_box"] = s.k_box;
  j["k_c"] = json_number(s.k_c);
  j["k_c_crossing"] = json_number(s.k_c_crossing);
  j["N_c"] = json_number(s.N_c);
  j["alpha_c"] = json_number(s.alpha_c);
  j["shear_rate"] = s.shear_rate;
  j["growth_rate"] = s.growth_rate;
  j["unstable"] = s.unstable;
  j["eigenvalues"] = eigenvalues_json(at_box);
  j["coefficients"] = to_json(coefficients);
  j["transient"] = to_json(transient);
  return j;
}

void write_dispersion_csv(const std::filesystem::path& file, const std::vector<Spectrum>& table) {
  std::ofstream out = open_csv(file);
  out << "k";
  for (Branch b : kAllBranches) out << ',' << branch_name(b) << "_re," << branch_name(b) << "_im";
  out << '\n';
  for (const Spectrum& s : table) {
    out << csv_number(s.k);
    for (Branch b : kAllBranches)
      out << ',' << csv_number(s[b].eigenvalue.real()) << ',' << csv_number(s[b].eigenvalue.imag());
    out << '\n';
  }
  check_written(out, file);
}

void write_kc_vs_alpha_csv(const std::filesystem::path& file,
                           const std::vector<AlphaCurvePoint>& curve) {
  std::ofstream out = open_csv(file);
  out << "alpha,k_c\n";
  for (const AlphaCurvePoint& p : curve)
    out << csv_number(p.alpha) << ',' << csv_number(p.k_c) << '\n';
  check_written(out, file);
}

void write_Nc_vs_alpha_csv(const std::filesystem::path& file,
                           const std::vector<AlphaCurvePoint>& curve) {
  std::ofstream out = open_csv(file);
  out << "alpha,N_c\n";
  for (const AlphaCurvePoint& p : curve)
    out << csv_number(p.alpha) << ',' << csv_number(p.N_c) << '\n';
  check_written(out, file);
}

void write_stability_diagram_csv(const std::filesystem::path& file, double particles,
                                 const std::vector<BoundaryPoint>& boundary) {
  std::ofstream out = open_csv(file);
  out << "# alpha_c(density) for N = " << csv_number(particles)
      << "; unstable below alpha_c; empty alpha_c: stable for every alpha\n";
  out << "density,alpha_c\n";
  for (const BoundaryPoint& p : boundary)
    out << csv_number(p.density) << ',' << csv_number(p.alpha_c) << '\n';
  check_written(out, file);
}

void write_stability_map_csv(const std::filesystem::path& file, double particles,
                             double temperature, const std::vector<double>& densities,
                             const std::vector<double>& alphas) {
  std::ofstream out = open_csv(file);
  out << "# N = " << csv_number(particles) << ", T = " << csv_number(temperature) << "\n";
  out << "density,alpha,k_c,N_c,growth_rate\n";
  for (double n : densities) {
    const double k = box_wavevector(n, particles);
    for (double alpha : alphas) {
      const LinearizedHydrodynamics op(n, temperature, alpha);
      const double kc = critical_wavevector_closed_form(op);
      out << csv_number(n) << ',' << csv_number(alpha) << ',' << csv_number(kc) << ','
          << csv_number(critical_particle_number(n, kc)) << ','
          << csv_number(spectrum(op, k).growth_rate()) << '\n';
    }
  }
  check_written(out, file);
}

}  // namespace granshear::theory
