#pragma once
// Serialisation of the theory's results for `granshear theory`: the JSON object of issue 4 and the
// tables behind the plots (python/granshear/theory_plots.py reads them). Nothing here writes a
// file: the command hands the tables to io.
#include <nlohmann/json.hpp>
#include <vector>

#include "core/number_table.hpp"
#include "theory/enskog.hpp"
#include "theory/propagator.hpp"
#include "theory/spectrum.hpp"
#include "theory/stability.hpp"

namespace granshear::theory {

// A finite number, or null (JSON has no NaN or infinity: null means "none" for alpha_c and
// "infinite" for N_c; see docs/theory.md).
nlohmann::ordered_json json_number(double x);

nlohmann::ordered_json to_json(const Coefficients& c);
// [{re, im, branch}, ...] in branch order.
nlohmann::ordered_json eigenvalues_json(const Spectrum& s);
nlohmann::ordered_json to_json(const TransientGain& g);

// The command's object: k_c, N_c, alpha_c, shear_rate, growth_rate, eigenvalues (at 2 pi / L),
// coefficients, and the context (density, alpha, temperature, particles, box_length, k_box,
// k_c_crossing, unstable, transient).
nlohmann::ordered_json theory_json(const StabilitySummary& summary,
                                   const Coefficients& coefficients, const Spectrum& at_box,
                                   const TransientGain& transient);

// d = 2 (no branch decomposition): the same object with `dimension` 2, `eigenvalues` a list of
// {re, im} sorted by decreasing real part (k along y) and `transient` null.
nlohmann::ordered_json theory_json_2d(const StabilitySummary& summary,
                                      const Coefficients& coefficients,
                                      const std::vector<Complex>& eigenvalues_at_box);

// {theta, k_c, k_c_crossing, L_c} per direction; box modes {m, l, k, theta, k_c, L_c,
// growth_rate, unstable}; the first box mode to turn unstable as L grows.
nlohmann::ordered_json directions_json(const std::vector<DirectionPoint>& directions);
nlohmann::ordered_json box_modes_json(const std::vector<BoxMode>& modes);
nlohmann::ordered_json to_json(const BoxMode& mode);

// The whole object `granshear theory --json` prints (and granshear.theory.summary returns): the
// d = 3 or d = 2 object above at the box wavevector, then `dimension`, `directions` (7 directions),
// `box_modes` (m, l up to 3), `first_unstable` (null if none) and `warnings` (the freezing warning
// above the hard-sphere freezing density, d = 3; empty otherwise).
nlohmann::ordered_json theory_command_json(const StabilitySummary& summary,
                                           const LinearizedHydrodynamics& op);

// The tables behind the plots, each a CSV file of `granshear theory --out` (written by io's
// write_csv_atomic; NaN: an empty field, "none").
//
// theta, k_c, k_c_crossing, L_c.
NumberTable directions_table(const std::vector<DirectionPoint>& directions);
// k, then growth_<theta in degrees> for each theta: the largest Re lambda against k per direction.
NumberTable growth_vs_k_table(const LinearizedHydrodynamics& op, double k_max, int points,
                              const std::vector<double>& thetas);
// k, then re/im of every branch: shear_x_re, shear_x_im, shear_y_re, ..., heat_im.
NumberTable dispersion_table(const std::vector<Spectrum>& table);
// alpha, k_c (alpha, k_c, N_c rows from critical_curve_vs_alpha).
NumberTable kc_vs_alpha_table(const std::vector<AlphaCurvePoint>& curve);
// alpha, N_c.
NumberTable Nc_vs_alpha_table(const std::vector<AlphaCurvePoint>& curve);
// density, alpha_c for the given N (no alpha_c: stable for every alpha).
NumberTable stability_diagram_table(double particles, const std::vector<BoundaryPoint>& boundary);
// Grid of (density, alpha) with k_c, N_c and the growth rate at 2 pi / L for N particles at T.
NumberTable stability_map_table(double particles, double temperature,
                                const std::vector<double>& densities,
                                const std::vector<double>& alphas, int dimension = kDimension);

}  // namespace granshear::theory
