#pragma once
// The run configuration: a TOML file, validated completely before anything runs, with
// `--set key=value` overrides, and written back (every default filled in) as config.toml.
// Keys, defaults and ranges: docs/configuration.md.
//
// Every problem is a ConfigError whose message names the key, the value given and what is
// allowed, e.g.
//   config: stage[1] ('production').alpha = 1.3 is out of range: must be in (0, 1]
//   config: unknown key 'system.Nn'; allowed keys in [system]: N, density, box, ...
//   config: system.N must be an integer, got string 'abc'
//   config: run.toml:4:9: syntax error: ...
// followed, where known, by the place it came from, "(at run.toml:12:9)".
#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/hard_sphere_phases.hpp"
#include "core/snapshot.hpp"
#include "io/error.hpp"
#include "rules/grain_model.hpp"
#include "rules/registry.hpp"

namespace granshear::io {

class ConfigError : public Error {
 public:
  ConfigError(std::string key, const std::string& message) : Error(message), key_(std::move(key)) {}
  // The offending key as written in the message ("system.N", "stage[1].alpha"); empty for
  // errors that concern no single key (syntax errors, unreadable file).
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Largest number density accepted: the one limit of core/hard_sphere_phases.hpp (n = 1.2, just
// below random close packing phi = pi n / 6 = 0.64, n = 1.22), which `granshear theory` shares.
inline constexpr double kMaxDensity = granshear::kMaxDensity;

struct ShearRate {
  bool energy_balance = false;  // "energy-balance": from the theory's steady state at T
  double value = 0.0;           // the shear rate a when !energy_balance
  static ShearRate fixed(double a) { return {false, a}; }
  static ShearRate balance() { return {true, 0.0}; }
  friend bool operator==(const ShearRate&, const ShearRate&) = default;
};

// Hard disks (system.dimension = 2, docs/two-dimensions.md): the largest area fraction accepted,
// phi = pi n sigma^2 / 4 = 0.8 (n = 1.0186), just below random close packing of disks (0.82).
inline constexpr double kMaxAreaFraction = 0.8;
// Mixtures (docs/mixtures.md): one [[species]] table.
struct SpeciesConfig {
  double diameter = 1.0;
  std::optional<double> mass;  // default diameter^3 (mass density 6/pi)
  double fraction = 0.0;       // of the N grains; the fractions sum to 1
  double mass_value() const { return mass ? *mass : diameter * diameter * diameter; }
  friend bool operator==(const SpeciesConfig&, const SpeciesConfig&) = default;
};

// Mixtures: [system.diameter_distribution], a continuous size distribution.
//   kind = "uniform":   min, max (0 < min < max)
//   kind = "lognormal": median > 0, log_sd in (0, 0.5] (standard deviation of ln d), truncated
//                       to median exp(+-3 log_sd)
// mass = diameter^mass_exponent (default 3: every grain of the same material).
struct DiameterDistribution {
  std::string kind = "uniform";
  double min = 0, max = 0;
  double median = 0, log_sd = 0;
  double mass_exponent = 3.0;
  double smallest() const { return kind == "uniform" ? min : median * std::exp(-3 * log_sd); }
  double largest() const { return kind == "uniform" ? max : median * std::exp(3 * log_sd); }
  friend bool operator==(const DiameterDistribution&, const DiameterDistribution&) = default;
};

struct SystemConfig {
  // 3: hard spheres (the default); 2: hard disks in the x-y plane (density is then n sigma^2,
  // box the square's side, lattice "hexagonal" or "square", model "smooth" only).
  int dimension = 3;
  std::optional<std::int64_t> N;  // required unless init_file gives it
  std::optional<double> density;  // n sigma^3; exactly one of density and box
  std::optional<double> box;      // L / sigma
  std::string lattice = "fcc";
  std::uint64_t seed = 1;
  double temperature = 1.0;              // initial granular temperature
  std::optional<std::string> init_file;  // extended XYZ state to start from
  // The grain model (rules/grain_model.hpp): "smooth" or "rough". Rough spheres have a moment
  // of inertia I = inertia_q m sigma^2 / 4 and start with Maxwell spins at
  // rotational_temperature (default: temperature).
  std::string model = "smooth";
  double inertia_q = 0.4;
  std::optional<double> rotational_temperature;
  bool rough() const { return model == "rough"; }
  // Mixtures (model = "mixture"): [[species]] or a diameter distribution (exactly one), the
  // packing fraction as a third way to give the density (exactly one of density, box,
  // packing_fraction; density is the number density N / L^3), and the relative growth rate of
  // the Lubachevsky-Stillinger compression that makes the initial state.
  std::vector<SpeciesConfig> species;
  std::optional<DiameterDistribution> diameter_distribution;
  std::optional<double> packing_fraction;
  double growth_rate = 0.05;
  bool mixture() const { return model == "mixture"; }
  double initial_rotational_temperature() const {
    return rotational_temperature ? *rotational_temperature : temperature;
  }
  friend bool operator==(const SystemConfig&, const SystemConfig&) = default;
};

struct StageConfig {
  std::string name;  // default "stage<index>" (0-based)
  double alpha = 1.0;
  ShearRate shear_rate;
  std::optional<std::uint64_t> collisions;  // exactly one of collisions and time
  std::optional<double> time;
  double tc = 0.0;  // TC-model time; 0 = off
  // The collision rule (rules/registry.hpp): its name (the stage key `rule`; empty: "tc" when
  // tc > 0, else "constant") and the values of its parameters other than alpha and tc, by key.
  std::string rule;
  std::map<std::string, double> rule_parameters;
  double beta = 1.0;  // tangential restitution (system.model = "rough" only)
  bool by_time() const { return time.has_value(); }
  friend bool operator==(const StageConfig&, const StageConfig&) = default;
};

struct OutputConfig {
  std::uint64_t every_collisions = 100000;               // sampling interval (unless every_time)
  std::optional<double> every_time;                      // sample by simulation time instead
  std::uint64_t snapshot_every_collisions = 0;           // 0 = only at the end of each stage
  std::uint64_t trajectory_every_collisions = 0;         // default: snapshot_every_collisions
  std::uint64_t checkpoint_every_collisions = 10000000;  // 0 = stage ends and signals only
  int profile_bins = 32;
  int local_flow_bins = 8;
  std::vector<int> modes{1, 2, 3};  // k = 2 pi m / L
  bool xyz = true;
  bool h5md = true;
  friend bool operator==(const OutputConfig&, const OutputConfig&) = default;
};

struct EngineConfig {
  std::optional<std::uint64_t> rebase_every_collisions;  // default chosen by the engine
  std::string cell_scheme = "cells";
  // The neighbour-shell engine (docs/engine.md): "auto" (by density), "on" or "off"; its skin
  // in sigma.
  std::string neighbour_shells = "auto";
  double shell_skin = 0.5;
  friend bool operator==(const EngineConfig&, const EngineConfig&) = default;
};

struct RunConfig {
  SystemConfig system;
  std::vector<StageConfig> stages;
  OutputConfig output;
  EngineConfig engine;
  // Informational, not compared by ==: the [meta] table as read (values as text) and where
  // the configuration came from.
  std::map<std::string, std::string> meta;
  std::string source;

  bool operator==(const RunConfig& o) const {
    return system == o.system && stages == o.stages && output == o.output && engine == o.engine;
  }
  // Box side L from box, or from N and density. Requires N (see resolve_initial_state).
  double box_length() const;
  // Index of the stage called `name`, if any.
  std::optional<std::size_t> find_stage(std::string_view name) const;
};

// The stage's collision rule with its parameters: alpha and tc from their keys, the others from
// rule_parameters (a missing one takes the rule's default). Throws std::invalid_argument for an
// unknown rule name or a parameter the rule does not have.
AnyRule stage_rule(const StageConfig& stage);

// The N diameters and masses (and species labels, -1 for a continuous distribution) of a
// mixture configuration: species in order with N_s = fraction N rounded (largest remainders),
// or N draws from the distribution with the system's seed.
struct MixtureGrains {
  std::vector<double> diameter, mass;
  std::vector<std::int32_t> species;
};
MixtureGrains mixture_grains(const SystemConfig& system);

// Mean of d^3 over the grains of a mixture configuration (exact for species and the uniform
// distribution, by quadrature for the truncated lognormal).
double mixture_mean_cube(const SystemConfig& system);

// The rough-sphere model of a stage (system.model = "rough"): its beta and the system's
// inertia_q.
RoughSpheres stage_rough_model(const SystemConfig& system, const StageConfig& stage);

// Apply one override "section.key=value" to a parsed (not yet validated) configuration:
// system.N=500, output.modes=[1,2], stage.production.alpha=0.6 (by name),
// stage.1.alpha=0.6 (by 0-based index). The value is read as a TOML value; a bare word
// (energy-balance, fcc, ../state.xyz) is taken as a string.
void apply_override(toml::table& root, std::string_view assignment);

// Parse and validate. Relative init_file paths are taken relative to base_dir when it is not
// empty (load_config passes the configuration file's directory).
RunConfig parse_config(std::string_view toml_text, const std::vector<std::string>& overrides = {},
                       std::string_view source_name = "<config>",
                       const std::filesystem::path& base_dir = {});
RunConfig load_config(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides = {});

// Validate an already parsed table (overrides already applied).
RunConfig config_from_table(const toml::table& root, std::string_view source_name = "<config>",
                            const std::filesystem::path& base_dir = {});

// One line "key = value\n" of a TOML file, written by toml++'s formatter (key quoting, string
// escapes, number format). A float is written with 6 significant digits where they read back
// exactly (0.7), else 17 (toml++ 3.3 has no shortest form). value: a string, bool, std::int64_t,
// double or toml::array.
std::string toml_line(const toml::table& single_entry);
template <class T>
std::string toml_line(std::string_view key, T&& value) {
  toml::table t;
  t.insert(key, std::forward<T>(value));
  return toml_line(t);
}

// The effective configuration as TOML with every default filled in, headed by a [meta] table
// with version, git_describe, seed and the `extra` entries. parse_config(to_toml(c)) == c.
std::string to_toml(const RunConfig& config, const std::map<std::string, std::string>& extra = {});

// With system.init_file: take N and (if neither density nor box is given) the box from the
// state read from that file, and check that values given in the configuration agree with it.
void resolve_initial_state(RunConfig& config, const Snapshot& initial);

// The key-name helpers of the validation above, for other validators of TOML files (the sweep
// file, apps/cmd_sweep.cpp): "a, b, c", and " (did you mean 'x'?)" for the allowed key closest to
// `key` (case-insensitive edit distance < 3), else "".
std::string join_keys(const std::vector<std::string>& keys);
std::string did_you_mean(std::string_view key, const std::vector<std::string>& allowed);

}  // namespace granshear::io
