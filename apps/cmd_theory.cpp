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
#include <vector>

#include "commands.hpp"
#include "core/hard_sphere_phases.hpp"
#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/number_format.hpp"
#include "python_runner.hpp"
#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/propagator.hpp"
#include "theory/report.hpp"
#include "theory/spectrum.hpp"
#include "theory/stability.hpp"

namespace granshear::apps {
namespace {

namespace th = granshear::theory;
namespace fs = std::filesystem;

constexpr int kUsageExit = 2;
constexpr double kDefaultParticles = 13500;  // the study's large system

struct TheoryOptions {
  std::optional<std::string> density, alpha, particles, box, temperature, dimension;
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
  int dimension = 3;
  double density, alpha, temperature, particles;
  bool particles_given, box_given;
  double box = 0.0;
};

Inputs validate(const TheoryOptions& o) {
  Inputs in{};
  if (o.dimension) {
    if (*o.dimension == "2") {
      in.dimension = 2;
    } else if (*o.dimension == "3") {
      in.dimension = 3;
    } else {
      usage_error("--dimension '" + *o.dimension +
                  "' is not allowed: 2 (hard disks) or 3 (hard spheres, the default)");
    }
  }
  const bool disks = in.dimension == 2;
  // Spheres: the range every command accepts (core/hard_sphere_phases.hpp), the same as the
  // configuration's; disks: up to random close packing.
  const double n_max =
      disks ? th::density_from_packing_fraction(th::random_close_packing_fraction(2), 2)
            : granshear::kMaxDensity;
  const std::string range = granshear::io::format_shortest(n_max);
  const std::string phi_text =
      granshear::io::format_shortest(th::packing_fraction(n_max, in.dimension));
  const std::string unit = disks ? "n sigma^2" : "n sigma^3";
  if (!o.density)
    usage_error("--density is required (number density " + unit + ", 0 < n <= " + range + ")");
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
    usage_error("--density " + *o.density + " is beyond random close packing" +
                (disks ? " of disks" : "") + ": allowed 0 < n <= " + range + " (packing fraction " +
                (disks ? "pi n / 4" : "pi n / 6") + " <= " + phi_text + ")");
  }
  if (!(in.temperature > 0.0)) {
    usage_error("--temperature " + *o.temperature + " is out of range: T must be > 0");
  }
  in.particles_given = o.particles.has_value();
  in.box_given = o.box.has_value();
  if (in.particles_given && in.box_given) {
    usage_error("--particles " + *o.particles + " and --box " + *o.box +
                " were both given: give one of them (the cell is a " +
                (disks ? "square, L = (N / n)^(1/2))" : "cube, L = (N / n)^(1/3))"));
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
    in.particles = in.density * in.box * in.box * (disks ? 1.0 : in.box);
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

struct DirectionalResults {
  std::vector<th::DirectionPoint> directions;
  std::vector<th::BoxMode> box_modes;
  th::BoxMode first;
};

DirectionalResults directional_results(const th::LinearizedHydrodynamics& op, double box_length) {
  DirectionalResults r;
  r.directions = th::critical_wavevector_vs_direction(op, 7);
  r.box_modes = th::box_modes(op, box_length, 3);
  r.first = th::first_unstable_box_mode(r.box_modes);
  return r;
}

double degrees(double theta) {
  return theta * 180.0 / std::numbers::pi;
}

void print_directions(const th::StabilitySummary& s, const DirectionalResults& r) {
  std::ostream& o = std::cout;
  const bool disks = s.dimension == 2;
  if (disks) {
    o << "\nstationary wavevectors (d = 2: k = k (0, 1), along the gradient direction y; the shear "
         "does not advect them):\n";
  } else {
    o << "\nstationary wavevectors k = k (0, sin theta, cos theta) (no x component: not advected "
         "by the shear; theta = 0 is z, 90 is y):\n";
  }
  o << "  " << std::setw(9) << "theta" << std::setw(14) << "k_c" << std::setw(14) << "L_c = 2pi/k_c"
    << '\n';
  for (const th::DirectionPoint& p : r.directions) {
    o << "  " << std::setw(9) << fmt(degrees(p.theta), 4) << std::setw(14) << fmt(p.k_c, 7)
      << std::setw(14) << fmt(p.L_c, 7) << '\n';
  }
  o << "  box modes k = (2 pi / L)(0, m, l) of the " << (disks ? "square" : "cube")
    << " L = " << fmt(s.box_length) << ", fastest first:\n";
  o << "  " << std::setw(3) << "m" << std::setw(4) << "l" << std::setw(12) << "k" << std::setw(9)
    << "theta" << std::setw(14) << "growth rate" << std::setw(14) << "L_c" << '\n';
  int shown = 0;
  for (const th::BoxMode& b : r.box_modes) {
    if (shown++ == 5) break;
    o << "  " << std::setw(3) << b.m << std::setw(4) << b.l << std::setw(12) << fmt(b.k, 6)
      << std::setw(9) << fmt(degrees(b.theta), 4) << std::setw(14) << fmt(b.growth_rate, 6)
      << std::setw(14) << fmt(b.L_c, 6) << (b.growth_rate > 0 ? "  UNSTABLE" : "") << '\n';
  }
  if (std::isfinite(r.first.L_c)) {
    o << "  first to turn unstable as the box grows: (m, l) = (" << r.first.m << ", " << r.first.l
      << "), theta = " << fmt(degrees(r.first.theta), 4) << " deg, at L = " << fmt(r.first.L_c, 7)
      << " (N = " << fmt(s.density * std::pow(r.first.L_c, s.dimension), 7) << ")\n";
  } else {
    o << "  no box mode turns unstable at any box size (k_c = 0 in every direction)\n";
  }
}

void print_human(const Inputs& in, const th::StabilitySummary& s, const th::Coefficients& c,
                 const th::LinearizedHydrodynamics& op, const th::Spectrum* sp,
                 const th::TransientGain* tg, const std::vector<th::Complex>& eig,
                 const DirectionalResults& dr) {
  std::ostream& o = std::cout;
  const bool disks = s.dimension == 2;
  o << "granshear theory: Navier-Stokes hydrodynamics with Enskog coefficients (Garzo & Dufty "
       "1999)"
    << (disks ? ", hard disks (d = 2)" : "") << "\n";
  o << "state: n = " << fmt(s.density)
    << " (phi = " << fmt(th::packing_fraction(s.density, s.dimension))
    << "), alpha = " << fmt(s.alpha) << ", T = " << fmt(s.temperature)
    << ", N = " << fmt(s.particles) << (in.particles_given || in.box_given ? "" : " (default)")
    << ", L = " << fmt(s.box_length) << "\n\n";
  o << "Enskog coefficients at (n, T):\n";
  auto row = [&](const char* name, double v, const char* what) {
    o << "  " << std::left << std::setw(8) << name << std::right << std::setw(14) << fmt(v, 8)
      << "  " << what << '\n';
  };
  row("chi", c.chi,
      disks ? "contact value of the pair distribution (Henderson)"
            : "contact value of the pair distribution (Carnahan-Starling)");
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
    << (disks ? "  (energy balance eta a^2 = n zeta0 T; a ~ sqrt(T))\n"
              : "  (energy balance eta a^2 = (3/2) n zeta0 T; a ~ sqrt(T))\n");
  o << (disks ? "\nlinear stability, perturbations along y (gradient direction; no z in d = 2):\n"
              : "\nlinear stability, perturbations along z (vorticity direction):\n");
  o << "  k_c = " << fmt(s.k_c, 8) << " (closed form), " << fmt(s.k_c_crossing, 8)
    << " (eigenvalue crossing); modes with k < k_c grow\n";
  o << (disks ? "  N_c = n (2 pi / k_c)^2 = " : "  N_c = n (2 pi / k_c)^3 = ") << fmt(s.N_c, 8)
    << "  (L_c = "
    << fmt(s.k_c > 0 && std::isfinite(s.k_c) ? 2 * std::numbers::pi / s.k_c : std::nan(""))
    << ")\n";
  o << "  alpha_c for N = " << fmt(s.particles) << ": " << fmt(s.alpha_c, 6)
    << (std::isnan(s.alpha_c) ? "  (stable for every alpha >= 0.005)"
                              : "  (unstable for alpha < alpha_c)")
    << '\n';
  o << "  box wavevector 2 pi / L = " << fmt(s.k_box, 8) << ": "
    << (s.unstable ? "UNSTABLE" : "stable") << ", growth rate " << fmt(s.growth_rate, 8) << '\n';
  if (sp != nullptr) {
    o << "\nspectrum at k = 2 pi / L (d/dt x = lambda x):\n";
    o << "  " << std::left << std::setw(9) << "branch" << std::right << std::setw(14) << "Re lambda"
      << std::setw(14) << "Im lambda"
      << "  character\n";
    for (const th::Mode& m : sp->modes) {
      o << "  " << std::left << std::setw(9) << th::branch_name(m.branch) << std::right
        << std::setw(14) << fmt(m.eigenvalue.real(), 7) << std::setw(14)
        << fmt(m.eigenvalue.imag(), 7) << "  " << th::describe(m, op) << '\n';
    }
  } else {
    o << "\nspectrum at k = 2 pi / L along y (d/dt x = lambda x; n, T, u_x, u_y are coupled by "
         "the shear, no branch labels):\n";
    for (const th::Complex& l : eig) {
      o << "  " << std::setw(14) << fmt(l.real(), 7) << std::setw(14) << fmt(l.imag(), 7) << '\n';
    }
  }
  if (tg != nullptr) {
    o << "\ntransient (non-modal) amplification at k = 2 pi / L, in thermal units:\n";
    o << "  u_y -> u_x: max |u_x(t)/u_y(0)| = a / (e nu k^2) = " << fmt(tg->lift_up_gain)
      << " at t = 1 / (nu k^2) = " << fmt(tg->lift_up_time) << '\n';
    if (tg->bounded) {
      o << "  largest gain of any perturbation: " << fmt(tg->max_gain)
        << " at t = " << fmt(tg->time_of_max) << '\n';
    } else {
      o << "  largest gain of any perturbation: unbounded (a mode grows at this k)\n";
    }
  }
  print_directions(s, dr);
}

void write_outputs(const Inputs& in, const th::StabilitySummary& s, const nlohmann::ordered_json& j,
                   const th::LinearizedHydrodynamics& op, const fs::path& dir, bool quiet) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    usage_error("--out " + dir.string() + ": cannot create the directory (" + ec.message() + ")");

  const int d = in.dimension;
  double k_max = 2.0 * s.k_box;
  if (s.k_c > 0.0 && std::isfinite(s.k_c)) k_max = std::max(k_max, 3.0 * s.k_c);
  k_max = std::max(k_max, 0.5);
  if (d == 3) {
    io::write_csv_atomic(dir / "dispersion.csv",
                         th::dispersion_table(th::dispersion(op, k_max, 401)));
  } else {
    std::error_code ignored;
    fs::remove(dir / "dispersion.csv", ignored);
  }
  const auto curve = th::critical_curve_vs_alpha(in.density, 191, 0.05, d);
  io::write_csv_atomic(dir / "kc_vs_alpha.csv", th::kc_vs_alpha_table(curve));
  io::write_csv_atomic(dir / "Nc_vs_alpha.csv", th::Nc_vs_alpha_table(curve));
  const double n_max = th::density_from_packing_fraction(th::random_close_packing_fraction(d), d);
  io::write_csv_atomic(dir / "stability_diagram.csv",
                       th::stability_diagram_table(
                           s.particles, th::stability_boundary(s.particles, 0.005, n_max, 245, d)));
  std::vector<double> densities, alphas;
  for (int i = 0; i < 61; ++i) densities.push_back(0.005 + (n_max - 0.005) * i / 60.0);
  for (int i = 0; i < 50; ++i) alphas.push_back(0.02 + 0.98 * i / 49.0);
  io::write_csv_atomic(dir / "stability_map.csv",
                       th::stability_map_table(s.particles, s.temperature, densities, alphas, d));
  io::write_csv_atomic(dir / "directions.csv",
                       th::directions_table(th::critical_wavevector_vs_direction(op, 91)));
  std::vector<double> thetas;
  if (d == 3) {
    for (double deg : {0.0, 30.0, 45.0, 60.0, 90.0}) thetas.push_back(deg * std::numbers::pi / 180);
  } else {
    thetas.push_back(0.5 * std::numbers::pi);
  }
  io::write_csv_atomic(dir / "growth_vs_k.csv", th::growth_vs_k_table(op, k_max, 400, thetas));
  io::write_file_atomic(dir / "theory.json", j.dump(2) + '\n');

  std::vector<std::string> args{dir.string()};
  if (quiet) args.emplace_back("--quiet");
  std::cout.flush();  // the report before the plotting module's lines
  const int rc = run_python_module("granshear.theory_plots", args);
  if (rc != 0) {
    std::cerr << "granshear theory: plotting failed (python -m granshear.theory_plots exited " << rc
              << "); the CSV and JSON files are in " << dir << '\n';
    throw CLI::RuntimeError(1);
  }
  if (!quiet)
    std::cout << "\nwrote " << (d == 3 ? "dispersion, " : "")
              << "k_c(alpha), N_c(alpha), stability diagram, k_c(theta) and growth rate vs k per "
                 "direction (CSV, PNG) and theory.json to "
              << dir.string() << '\n';
}

void run_theory(const TheoryOptions& o) {
  const Inputs in = validate(o);
  const th::StabilitySummary s =
      th::stability_summary(in.density, in.alpha, in.particles, in.temperature, in.dimension);
  const th::LinearizedHydrodynamics op =
      th::LinearizedHydrodynamics::steady(in.density, in.temperature, in.alpha, in.dimension);
  const th::Coefficients c = op.coefficients().value;
  const nlohmann::ordered_json j = th::theory_command_json(s, op);
  for (const auto& w : j["warnings"]) {
    std::cerr << "granshear theory: warning: " << w.get<std::string>() << '\n';
  }
  if (o.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    const DirectionalResults dr = directional_results(op, s.box_length);
    std::optional<th::Spectrum> sp;
    std::optional<th::TransientGain> tg;
    std::vector<th::Complex> eig;
    if (in.dimension == 3) {
      sp = th::spectrum(op, s.k_box);
      tg = th::transient_gain(op, s.k_box);
    } else {
      eig = th::directional_eigenvalues(op, s.k_box, 0.5 * std::numbers::pi);
    }
    print_human(in, s, c, op, sp ? &*sp : nullptr, tg ? &*tg : nullptr, eig, dr);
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
  text("--density", opt->density,
       "number density n sigma^3, 0 < n <= 1.2 (phi <= 0.628); d = 2: n sigma^2, "
       "0 < n <= 1.0441 (phi <= 0.82)");
  text("--alpha", opt->alpha, "coefficient of normal restitution, 0 < alpha <= 1");
  text("--particles", opt->particles,
       "particles in the cubic (d = 2: square) cell (default 13500)");
  text("--box", opt->box, "side L of the cell (instead of --particles)");
  cmd->add_option_function<std::string>(
         "--dimension", [opt](const std::string& v) { opt->dimension = v; },
         "3 (hard spheres, default) or 2 (hard disks; k along y)")
      ->type_name("D");
  text("--temperature", opt->temperature, "granular temperature T (default 1)");
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the report");
  cmd->add_option("--out", opt->out,
                  "directory for dispersion.csv, kc_vs_alpha.csv, Nc_vs_alpha.csv, "
                  "stability_diagram.csv, stability_map.csv, directions.csv, growth_vs_k.csv, "
                  "theory.json and PNG plots")
      ->type_name("DIR");
  cmd->callback([opt]() { run_theory(*opt); });
}

}  // namespace granshear::apps
