// granshear theory: Enskog coefficients, the energy-balance shear rate, and the linear stability of
// uniform shear (k_c, N_c, alpha_c, the spectrum at k = 2 pi / L) for one (n, alpha, N).
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "core/hard_sphere_phases.hpp"
#include "io/number_format.hpp"
#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/propagator.hpp"
#include "theory/report.hpp"
#include "theory/spectrum.hpp"
#include "theory/stability.hpp"

#ifndef GRANSHEAR_PYTHON_DIR
#define GRANSHEAR_PYTHON_DIR "python"
#endif
#ifndef GRANSHEAR_PYTHON_EXECUTABLE
#define GRANSHEAR_PYTHON_EXECUTABLE "/usr/bin/python3"
#endif

namespace granshear::apps {
namespace {

namespace th = granshear::theory;
namespace fs = std::filesystem;

constexpr int kUsageExit = 2;
constexpr double kDefaultParticles = 13500;  // the study's large system

struct TheoryOptions {
  std::optional<std::string> density, alpha, particles, box, temperature;
  bool json = false;
  std::string out;
};

[[noreturn]] void usage_error(const std::string& message) {
  std::cerr << "granshear theory: " << message << '\n';
  throw CLI::RuntimeError(kUsageExit);
}

double parse_number(const std::string& option, const std::string& text) {
  double x = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(first, last, x);
  if (ec != std::errc() || ptr != last || !std::isfinite(x)) {
    usage_error(option + " '" + text + "' is not a finite number");
  }
  return x;
}

struct Inputs {
  double density, alpha, temperature, particles;
  bool particles_given, box_given;
  double box = 0.0;
};

Inputs validate(const TheoryOptions& o) {
  Inputs in{};
  // The range every command accepts (core/hard_sphere_phases.hpp), the same as the configuration's.
  const double n_max = granshear::kMaxDensity;
  const std::string range = granshear::io::format_shortest(n_max);
  if (!o.density)
    usage_error("--density is required (number density n sigma^3, 0 < n <= " + range + ")");
  if (!o.alpha) usage_error("--alpha is required (coefficient of restitution, 0 < alpha <= 1)");
  in.density = parse_number("--density", *o.density);
  in.alpha = parse_number("--alpha", *o.alpha);
  in.temperature = o.temperature ? parse_number("--temperature", *o.temperature) : 1.0;
  if (!(in.alpha > 0.0 && in.alpha <= 1.0)) {
    usage_error("--alpha " + *o.alpha +
                " is out of range: the coefficient of restitution must be in (0, 1]");
  }
  if (!(in.density > 0.0)) {
    usage_error("--density " + *o.density + " is out of range: the density must be > 0 (and <= " +
                range + ", just below random close packing)");
  }
  if (in.density > n_max) {
    usage_error("--density " + *o.density + " is beyond random close packing: allowed 0 < n <= " +
                range + " (packing fraction pi n / 6 <= 0.628; random close packing is 0.64)");
  }
  if (!(in.temperature > 0.0)) {
    usage_error("--temperature " + *o.temperature + " is out of range: T must be > 0");
  }
  in.particles_given = o.particles.has_value();
  in.box_given = o.box.has_value();
  if (in.particles_given && in.box_given) {
    usage_error("--particles " + *o.particles + " and --box " + *o.box +
                " were both given: give one of them (the cell is a cube, L = (N / n)^(1/3))");
  }
  in.particles = kDefaultParticles;
  if (in.particles_given) {
    in.particles = parse_number("--particles", *o.particles);
    if (!(in.particles >= 1.0) || std::floor(in.particles) != in.particles) {
      usage_error("--particles " + *o.particles +
                  " is not allowed: the particle number N must be a positive integer");
    }
  }
  if (in.box_given) {
    in.box = parse_number("--box", *o.box);
    if (!(in.box > 0.0)) {
      usage_error("--box " + *o.box + " is not allowed: the box side L must be > 0");
    }
    in.particles = in.density * in.box * in.box * in.box;
  }
  return in;
}

std::string fmt(double x, int precision = 6) {
  if (std::isnan(x)) return "none";
  if (std::isinf(x)) return x > 0 ? "infinity" : "-infinity";
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

void print_human(const Inputs& in, const th::StabilitySummary& s, const th::Coefficients& c,
                 const th::LinearizedHydrodynamics& op, const th::Spectrum& sp,
                 const th::TransientGain& tg) {
  std::ostream& o = std::cout;
  o << "granshear theory: Navier-Stokes hydrodynamics with Enskog coefficients (Garzo & Dufty "
       "1999)\n";
  o << "state: n = " << fmt(s.density) << " (phi = " << fmt(th::packing_fraction(s.density))
    << "), alpha = " << fmt(s.alpha) << ", T = " << fmt(s.temperature)
    << ", N = " << fmt(s.particles) << (in.particles_given || in.box_given ? "" : " (default)")
    << ", L = " << fmt(s.box_length) << "\n\n";
  o << "Enskog coefficients at (n, T):\n";
  auto row = [&](const char* name, double v, const char* what) {
    o << "  " << std::left << std::setw(8) << name << std::right << std::setw(14) << fmt(v, 8)
      << "  " << what << '\n';
  };
  row("chi", c.chi, "contact value of the pair distribution (Carnahan-Starling)");
  row("cstar", c.cstar, "Sonine coefficient c* = 2 a2");
  row("p", c.p, "pressure");
  row("eta", c.eta, "shear viscosity");
  row("gamma", c.gamma, "bulk viscosity");
  row("kappa", c.kappa, "thermal conductivity");
  row("mu", c.mu, "density-gradient heat-flux coefficient");
  row("zeta0", c.zeta0, "cooling rate (d_t T = -zeta0 T)");
  row("zeta_U", c.zeta_U, "first-order cooling coefficient (xi1 = zeta_U T div u)");
  o << "\nuniform shear at T = " << fmt(s.temperature)
    << ": shear rate a = " << fmt(s.shear_rate, 8)
    << "  (energy balance eta a^2 = (3/2) n zeta0 T; a ~ sqrt(T))\n";
  o << "\nlinear stability, perturbations along z (vorticity direction):\n";
  o << "  k_c = " << fmt(s.k_c, 8) << " (closed form), " << fmt(s.k_c_crossing, 8)
    << " (eigenvalue crossing); modes with k < k_c grow\n";
  o << "  N_c = n (2 pi / k_c)^3 = " << fmt(s.N_c, 8) << "  (L_c = "
    << fmt(s.k_c > 0 && std::isfinite(s.k_c) ? 2 * std::numbers::pi / s.k_c : std::nan(""))
    << ")\n";
  o << "  alpha_c for N = " << fmt(s.particles) << ": " << fmt(s.alpha_c, 6)
    << (std::isnan(s.alpha_c) ? "  (stable for every alpha >= 0.005)"
                              : "  (unstable for alpha < alpha_c)")
    << '\n';
  o << "  box wavevector 2 pi / L = " << fmt(s.k_box, 8) << ": "
    << (s.unstable ? "UNSTABLE" : "stable") << ", growth rate " << fmt(s.growth_rate, 8) << '\n';
  o << "\nspectrum at k = 2 pi / L (d/dt x = lambda x):\n";
  o << "  " << std::left << std::setw(9) << "branch" << std::right << std::setw(14) << "Re lambda"
    << std::setw(14) << "Im lambda"
    << "  character\n";
  for (const th::Mode& m : sp.modes) {
    o << "  " << std::left << std::setw(9) << th::branch_name(m.branch) << std::right
      << std::setw(14) << fmt(m.eigenvalue.real(), 7) << std::setw(14)
      << fmt(m.eigenvalue.imag(), 7) << "  " << th::describe(m, op) << '\n';
  }
  o << "\ntransient (non-modal) amplification at k = 2 pi / L, in thermal units:\n";
  o << "  u_y -> u_x: max |u_x(t)/u_y(0)| = a / (e nu k^2) = " << fmt(tg.lift_up_gain)
    << " at t = 1 / (nu k^2) = " << fmt(tg.lift_up_time) << '\n';
  if (tg.bounded) {
    o << "  largest gain of any perturbation: " << fmt(tg.max_gain)
      << " at t = " << fmt(tg.time_of_max) << '\n';
  } else {
    o << "  largest gain of any perturbation: unbounded (a mode grows at this k)\n";
  }
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) {
    if (ch == '\'') {
      q += "'\\''";
    } else {
      q += ch;
    }
  }
  return q + "'";
}

void write_outputs(const Inputs& in, const th::StabilitySummary& s, const nlohmann::ordered_json& j,
                   const th::LinearizedHydrodynamics& op, const fs::path& dir, bool quiet) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    usage_error("--out " + dir.string() + ": cannot create the directory (" + ec.message() + ")");

  double k_max = 2.0 * s.k_box;
  if (s.k_c > 0.0 && std::isfinite(s.k_c)) k_max = std::max(k_max, 3.0 * s.k_c);
  k_max = std::max(k_max, 0.5);
  th::write_dispersion_csv(dir / "dispersion.csv", th::dispersion(op, k_max, 401));
  const auto curve = th::critical_curve_vs_alpha(in.density, 191, 0.05);
  th::write_kc_vs_alpha_csv(dir / "kc_vs_alpha.csv", curve);
  th::write_Nc_vs_alpha_csv(dir / "Nc_vs_alpha.csv", curve);
  const double n_max = th::density_from_packing_fraction(th::kRandomClosePackingFraction);
  th::write_stability_diagram_csv(dir / "stability_diagram.csv", s.particles,
                                  th::stability_boundary(s.particles, 0.005, n_max, 245));
  std::vector<double> densities, alphas;
  for (int i = 0; i < 61; ++i) densities.push_back(0.005 + (n_max - 0.005) * i / 60.0);
  for (int i = 0; i < 50; ++i) alphas.push_back(0.02 + 0.98 * i / 49.0);
  th::write_stability_map_csv(dir / "stability_map.csv", s.particles, s.temperature, densities,
                              alphas);
  {
    std::ofstream f(dir / "theory.json");
    f << j.dump(2) << '\n';
    if (!f) usage_error("--out " + dir.string() + ": cannot write theory.json");
  }

  const fs::path script = fs::path(GRANSHEAR_PYTHON_DIR) / "granshear" / "theory_plots.py";
  std::string cmd = shell_quote(GRANSHEAR_PYTHON_EXECUTABLE) + " " + shell_quote(script.string()) +
                    " " + shell_quote(dir.string());
  if (quiet) cmd += " 1>&2";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "granshear theory: plotting failed (" << cmd << " returned " << rc
              << "); the CSV and JSON files are in " << dir << '\n';
    throw CLI::RuntimeError(1);
  }
  if (!quiet)
    std::cout << "\nwrote dispersion, k_c(alpha), N_c(alpha), stability diagram (CSV, PNG) and "
                 "theory.json to "
              << dir.string() << '\n';
}

void run_theory(const TheoryOptions& o) {
  const Inputs in = validate(o);
  const th::StabilitySummary s =
      th::stability_summary(in.density, in.alpha, in.particles, in.temperature);
  const th::LinearizedHydrodynamics op(in.density, in.temperature, in.alpha);
  const th::Coefficients c = op.coefficients().value;
  const th::Spectrum sp = th::spectrum(op, s.k_box);
  const th::TransientGain tg = th::transient_gain(op, s.k_box);
  nlohmann::ordered_json j = th::theory_json(s, c, sp, tg);
  // Above the freezing density the fluid theory does not apply: say so (stderr, and in the JSON).
  const std::string freezing = granshear::freezing_warning(in.density);
  if (!freezing.empty()) std::cerr << "granshear theory: warning: " << freezing << '\n';
  j["warnings"] = freezing.empty() ? nlohmann::ordered_json::array()
                                   : nlohmann::ordered_json::array({freezing});
  if (o.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    print_human(in, s, c, op, sp, tg);
  }
  if (!o.out.empty()) write_outputs(in, s, j, op, o.out, o.json);
}

}  // namespace

void register_theory_command(CLI::App& app) {
  auto opt = std::make_shared<TheoryOptions>();
  CLI::App* cmd = app.add_subcommand(
      "theory",
      "Kinetic theory of uniform shear: Enskog coefficients, energy-balance shear rate, critical "
      "wavevector k_c, critical size N_c, critical alpha_c and the spectrum at k = 2 pi / L");
  auto text = [&](const char* name, std::optional<std::string>& target, const char* help) {
    cmd->add_option_function<std::string>(
           name, [&target](const std::string& v) { target = v; }, help)
        ->type_name("NUM");
  };
  text("--density", opt->density, "number density n sigma^3, 0 < n <= 1.2 (phi <= 0.628)");
  text("--alpha", opt->alpha, "coefficient of normal restitution, 0 < alpha <= 1");
  text("--particles", opt->particles, "particles in the cubic cell (default 13500)");
  text("--box", opt->box, "side L of the cubic cell (instead of --particles)");
  text("--temperature", opt->temperature, "granular temperature T (default 1)");
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the report");
  cmd->add_option("--out", opt->out,
                  "directory for dispersion.csv, kc_vs_alpha.csv, Nc_vs_alpha.csv, "
                  "stability_diagram.csv, theory.json and PNG plots")
      ->type_name("DIR");
  cmd->callback([opt]() { run_theory(*opt); });
}

}  // namespace granshear::apps
