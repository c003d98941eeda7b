#include "theory/report.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>

#include "core/hard_sphere_phases.hpp"

namespace granshear::theory {
namespace {

// A number in a table's comment line, at round-trip precision ("%.17g"; integers as integers), as
// the table's fields are written.
std::string number_text(double x) {
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  return std::string(buf, res.ptr);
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

nlohmann::ordered_json theory_json_2d(const StabilitySummary& s, const Coefficients& coefficients,
                                      const std::vector<Complex>& eigenvalues_at_box) {
  nlohmann::ordered_json j;
  j["density"] = s.density;
  j["alpha"] = s.alpha;
  j["temperature"] = s.temperature;
  j["particles"] = s.particles;
  j["box_length"] = s.box_length;
  j["k_box"] = s.k_box;
  j["k_c"] = json_number(s.k_c);
  j["k_c_crossing"] = json_number(s.k_c_crossing);
  j["N_c"] = json_number(s.N_c);
  j["alpha_c"] = json_number(s.alpha_c);
  j["shear_rate"] = s.shear_rate;
  j["growth_rate"] = s.growth_rate;
  j["unstable"] = s.unstable;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Complex& l : eigenvalues_at_box) list.push_back({{"re", l.real()}, {"im", l.imag()}});
  j["eigenvalues"] = list;
  j["coefficients"] = to_json(coefficients);
  j["transient"] = nullptr;
  return j;
}

nlohmann::ordered_json directions_json(const std::vector<DirectionPoint>& directions) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const DirectionPoint& p : directions) {
    list.push_back({{"theta", p.theta},
                    {"k_c", json_number(p.k_c)},
                    {"k_c_crossing", json_number(p.k_c_crossing)},
                    {"L_c", json_number(p.L_c)}});
  }
  return list;
}

nlohmann::ordered_json to_json(const BoxMode& b) {
  return {{"m", b.m},
          {"l", b.l},
          {"k", b.k},
          {"theta", b.theta},
          {"k_c", json_number(b.k_c)},
          {"L_c", json_number(b.L_c)},
          {"growth_rate", b.growth_rate},
          {"unstable", b.growth_rate > 0.0}};
}

nlohmann::ordered_json box_modes_json(const std::vector<BoxMode>& modes) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const BoxMode& b : modes) list.push_back(to_json(b));
  return list;
}

nlohmann::ordered_json theory_command_json(const StabilitySummary& s,
                                           const LinearizedHydrodynamics& op) {
  const Coefficients c = op.coefficients().value;
  nlohmann::ordered_json j;
  if (s.dimension == 3) {
    j = theory_json(s, c, spectrum(op, s.k_box), transient_gain(op, s.k_box));
  } else {
    j = theory_json_2d(s, c, directional_eigenvalues(op, s.k_box, 0.5 * std::numbers::pi));
  }
  const std::vector<BoxMode> modes = box_modes(op, s.box_length, 3);
  const BoxMode first = first_unstable_box_mode(modes);
  j["dimension"] = s.dimension;
  j["directions"] = directions_json(critical_wavevector_vs_direction(op, 7));
  j["box_modes"] = box_modes_json(modes);
  j["first_unstable"] = std::isfinite(first.L_c) ? to_json(first) : nullptr;
  // Above the freezing density the fluid theory does not apply (core/hard_sphere_phases.hpp).
  const std::string freezing = s.dimension == 3 ? freezing_warning(s.density) : std::string();
  j["warnings"] = freezing.empty() ? nlohmann::ordered_json::array()
                                   : nlohmann::ordered_json::array({freezing});
  return j;
}

NumberTable directions_table(const std::vector<DirectionPoint>& directions) {
  NumberTable t{{}, {"theta", "k_c", "k_c_crossing", "L_c"}, {}};
  for (const DirectionPoint& p : directions)
    t.rows.push_back({p.theta, p.k_c, p.k_c_crossing, p.L_c});
  return t;
}

NumberTable growth_vs_k_table(const LinearizedHydrodynamics& op, double k_max, int points,
                              const std::vector<double>& thetas) {
  NumberTable t;
  t.columns.push_back("k");
  for (double theta : thetas) {
    std::ostringstream name;
    name << std::setprecision(6) << theta * 180.0 / std::numbers::pi;
    t.columns.push_back("growth_" + name.str());
  }
  for (int i = 1; i <= points; ++i) {
    const double k = k_max * i / points;
    std::vector<double> row{k};
    for (double theta : thetas) row.push_back(growth_rate(op, k, theta));
    t.rows.push_back(std::move(row));
  }
  return t;
}

NumberTable dispersion_table(const std::vector<Spectrum>& table) {
  NumberTable t;
  t.columns.push_back("k");
  for (Branch b : kAllBranches) {
    t.columns.push_back(std::string(branch_name(b)) + "_re");
    t.columns.push_back(std::string(branch_name(b)) + "_im");
  }
  for (const Spectrum& s : table) {
    std::vector<double> row{s.k};
    for (Branch b : kAllBranches) {
      row.push_back(s[b].eigenvalue.real());
      row.push_back(s[b].eigenvalue.imag());
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

NumberTable kc_vs_alpha_table(const std::vector<AlphaCurvePoint>& curve) {
  NumberTable t{{}, {"alpha", "k_c"}, {}};
  for (const AlphaCurvePoint& p : curve) t.rows.push_back({p.alpha, p.k_c});
  return t;
}

NumberTable Nc_vs_alpha_table(const std::vector<AlphaCurvePoint>& curve) {
  NumberTable t{{}, {"alpha", "N_c"}, {}};
  for (const AlphaCurvePoint& p : curve) t.rows.push_back({p.alpha, p.N_c});
  return t;
}

NumberTable stability_diagram_table(double particles, const std::vector<BoundaryPoint>& boundary) {
  NumberTable t{{"alpha_c(density) for N = " + number_text(particles) +
                 "; unstable below alpha_c; empty alpha_c: stable for every alpha"},
                {"density", "alpha_c"},
                {}};
  for (const BoundaryPoint& p : boundary) t.rows.push_back({p.density, p.alpha_c});
  return t;
}

NumberTable stability_map_table(double particles, double temperature,
                                const std::vector<double>& densities,
                                const std::vector<double>& alphas, int dimension) {
  NumberTable t{{"N = " + number_text(particles) + ", T = " + number_text(temperature)},
                {"density", "alpha", "k_c", "N_c", "growth_rate"},
                {}};
  for (double n : densities) {
    const double k = box_wavevector(n, particles, dimension);
    for (double alpha : alphas) {
      const LinearizedHydrodynamics op =
          LinearizedHydrodynamics::steady(n, temperature, alpha, dimension);
      const double kc = critical_wavevector_closed_form(op);
      t.rows.push_back(
          {n, alpha, kc, critical_particle_number(n, kc, dimension), growth_rate(op, k)});
    }
  }
  return t;
}

}  // namespace granshear::theory
