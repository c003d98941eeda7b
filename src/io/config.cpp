#include "io/config.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "core/disk_lattice.hpp"
#include "core/rng.hpp"
#include "engine/mixture_state.hpp"
#include "granshear/version.hpp"
#include "io/atomic_file.hpp"
#include "io/number_format.hpp"

namespace granshear::io {
namespace {

using namespace std::string_literals;

const std::vector<std::string> kTopKeys = {"system", "stage", "output",
                                           "engine", "meta",  "species"};
const std::vector<std::string> kSystemKeys = {
    "N", "density", "box", "lattice", "seed", "temperature", "init_file", "model", "inertia_q",
    "rotational_temperature", "dimension", "area_fraction",
    // mixtures (docs/mixtures.md)
    "packing_fraction", "diameter_distribution", "growth_rate"};
const std::vector<std::string> kSpeciesKeys = {"diameter", "mass", "fraction"};
const std::vector<std::string> kDistributionKeys = {"kind",   "min",    "max",
                                                    "median", "log_sd", "mass_exponent"};
const std::vector<std::string> kModels = {"smooth", "rough", "mixture"};
// The stage keys: the fixed ones, `rule`, and the parameters of every collision rule
// (rules/registry.hpp).
std::vector<std::string> stage_keys() {
  std::vector<std::string> k = {"name", "alpha", "shear_rate", "collisions",
                                "time", "tc",    "rule",       "beta"};
  Rules::for_each([&](auto rule) {
    for (const auto& p : decltype(rule)::type::parameters()) {
      if (std::find(k.begin(), k.end(), p.key) == k.end()) k.emplace_back(p.key);
    }
  });
  return k;
}
const std::vector<std::string> kStageKeys = stage_keys();
const std::vector<std::string> kOutputKeys = {"every_collisions",
                                              "every_time",
                                              "snapshot_every_collisions",
                                              "trajectory_every_collisions",
                                              "checkpoint_every_collisions",
                                              "profile_bins",
                                              "local_flow_bins",
                                              "modes",
                                              "xyz",
                                              "h5md"};
const std::vector<std::string> kEngineKeys = {"rebase_every_collisions", "cell_scheme",
                                              "neighbour_shells", "shell_skin"};

constexpr std::int64_t kMaxParticles = std::numeric_limits<std::int32_t>::max();
constexpr std::uint64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
constexpr int kMaxBins = 1000000;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(std::string_view key, const std::vector<std::string>& allowed) {
  std::string best;
  std::size_t best_d = 3;  // suggest only close matches
  for (const auto& a : allowed) {
    const std::size_t d = edit_distance(key, a);
    if (d < best_d) {
      best_d = d;
      best = a;
    }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

std::string location(const toml::node* n) {
  if (!n) return "";
  const auto& src = n->source();
  if (!src.path || src.path->empty()) return "";
  const std::string& p = *src.path;
  if (p.rfind("--set", 0) == 0) return " (from " + p + ")";
  if (src.begin.line == 0) return " (in " + p + ")";
  return " (at " + p + ":" + std::to_string(src.begin.line) + ":" +
         std::to_string(src.begin.column) + ")";
}

// The value as it would be shown to the user: 1.3, 'abc', true, [1, 2].
std::string show(const toml::node& n) {
  if (auto v = n.as_string()) return "'" + v->get() + "'";
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_floating_point()) return format_shortest(v->get());
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  std::ostringstream os;
  n.visit([&](const auto& x) { os << x; });
  std::string s = os.str();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// "string 'abc'", "integer 5", "array [1, 2]" for type errors.
std::string show_typed(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string " + show(n);
    case toml::node_type::integer:
      return "integer " + show(n);
    case toml::node_type::floating_point:
      return "float " + show(n);
    case toml::node_type::boolean:
      return "boolean " + show(n);
    case toml::node_type::array:
      return "array " + show(n);
    case toml::node_type::table:
      return "table";
    default:
      return "date/time " + show(n);
  }
}

bool is_bare_word(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c)) ||
        std::string_view("\"'[]{},=#").find(c) != std::string_view::npos) {
      return false;
    }
  }
  return true;
}

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool valid_stage_name(std::string_view s) {
  if (s.empty() || s.size() > 64 || all_digits(s)) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

// Label of stage i in messages: "stage[1] ('production')", or "stage[1]" when unnamed.
std::string stage_label(std::size_t i, const toml::table* t) {
  std::string label = "stage[" + std::to_string(i) + "]";
  if (t) {
    if (const auto* n = t->get("name"); n && n->is_string()) {
      label += " ('" + n->as_string()->get() + "')";
    }
  }
  return label;
}

[[noreturn]] void unknown_key(const std::string& full_key, const std::string& section_desc,
                              std::string_view key, const std::vector<std::string>& allowed,
                              const std::string& where) {
  throw ConfigError(full_key, "config: unknown key '" + full_key + "'; allowed keys in " +
                                  section_desc + ": " + join(allowed) + suggestion(key, allowed) +
                                  where);
}

// ---------------------------------------------------------------------------------------------
// Typed access to one table with key-path aware messages.

class Section {
 public:
  Section(const toml::table* t, std::string prefix) : t_(t), prefix_(std::move(prefix)) {}

  std::string key(std::string_view k) const { return prefix_ + "." + std::string(k); }
  const toml::node* node(std::string_view k) const { return t_ ? t_->get(k) : nullptr; }
  bool has(std::string_view k) const { return node(k) != nullptr; }

  [[noreturn]] void type_error(std::string_view k, const std::string& expected) const {
    const toml::node* n = node(k);
    throw ConfigError(key(k), "config: " + key(k) + " must be " + expected + ", got " +
                                  show_typed(*n) + location(n));
  }
  [[noreturn]] void range_error(std::string_view k, const std::string& allowed,
                                const std::string& why = "") const {
    const toml::node* n = node(k);
    throw ConfigError(key(k), "config: " + key(k) + " = " + show(*n) +
                                  " is out of range: " + allowed + why + location(n));
  }
  [[noreturn]] void value_error(std::string_view k, const std::string& problem) const {
    const toml::node* n = node(k);
    throw ConfigError(key(k), "config: " + key(k) + " = " + show(*n) + " " + problem + location(n));
  }

  std::optional<double> number(std::string_view k) const {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    double v;
    if (auto i = n->as_integer()) {
      v = static_cast<double>(i->get());
    } else if (auto f = n->as_floating_point()) {
      v = f->get();
    } else {
      type_error(k, "a number");
    }
    if (!std::isfinite(v)) type_error(k, "a finite number");
    return v;
  }

  // An integer; an integer-valued float (5e7) is accepted.
  std::optional<std::int64_t> integer(std::string_view k) const {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (auto i = n->as_integer()) return i->get();
    if (auto f = n->as_floating_point()) {
      const double v = f->get();
      if (!std::isfinite(v) || std::floor(v) != v) type_error(k, "a whole number");
      if (std::abs(v) >= 9.2233720368547758e18) {
        range_error(k, "must be at most " + std::to_string(kMaxCount));
      }
      return static_cast<std::int64_t>(v);
    }
    type_error(k, "an integer");
  }

  std::optional<std::uint64_t> count(std::string_view k, bool allow_zero) const {
    const auto v = integer(k);
    if (!v) return std::nullopt;
    if (*v < 0 || (*v == 0 && !allow_zero)) {
      range_error(k, allow_zero ? "must be >= 0" : "must be > 0");
    }
    return static_cast<std::uint64_t>(*v);
  }

  std::optional<std::string> string(std::string_view k) const {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (auto s = n->as_string()) return s->get();
    type_error(k, "a string");
  }

  std::optional<bool> boolean(std::string_view k) const {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (auto b = n->as_boolean()) return b->get();
    type_error(k, "a boolean (true or false)");
  }

  void check_keys(const std::vector<std::string>& allowed, const std::string& section_desc) const {
    if (!t_) return;
    for (const auto& [k, v] : *t_) {
      const std::string_view ks = k.str();
      if (std::find(allowed.begin(), allowed.end(), ks) == allowed.end()) {
        unknown_key(key(ks), section_desc, ks, allowed, location(&v));
      }
    }
  }

  const std::string& prefix() const { return prefix_; }

 private:
  const toml::table* t_;
  std::string prefix_;
};

const toml::table* sub_table(const toml::table& root, std::string_view name) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (auto t = n->as_table()) return t;
  throw ConfigError(std::string(name), "config: '" + std::string(name) + "' must be a table ([" +
                                           std::string(name) + "]), got " + show_typed(*n) +
                                           location(n));
}

std::string fcc_message(std::int64_t N) {
  std::int64_t m = static_cast<std::int64_t>(std::cbrt(static_cast<double>(N) / 4.0));
  while (m > 0 && 4 * m * m * m > N) --m;
  while (4 * (m + 1) * (m + 1) * (m + 1) <= N) ++m;
  const std::int64_t hi = m + 1;
  std::string s = "nearest valid values: ";
  if (m >= 1) {
    s += std::to_string(4 * m * m * m) + " (M = " + std::to_string(m) + ") and ";
  }
  s += std::to_string(4 * hi * hi * hi) + " (M = " + std::to_string(hi) + ")";
  return s;
}

bool is_fcc_number(std::int64_t N) {
  if (N <= 0 || N % 4 != 0) return false;
  const std::int64_t q = N / 4;
  std::int64_t m = static_cast<std::int64_t>(std::llround(std::cbrt(static_cast<double>(q))));
  for (std::int64_t k = std::max<std::int64_t>(1, m - 1); k <= m + 1; ++k) {
    if (k * k * k == q) return true;
  }
  return false;
}

std::string density_limit_note(double n) {
  const double phi = M_PI * n / 6.0;
  return " (packing fraction phi = pi n / 6 = " + format_shortest(std::round(phi * 1000) / 1000) +
         "; random close packing is phi = 0.64)";
}

// [system] with dimension = 2 (hard disks, docs/two-dimensions.md): the keys of read_system()
// with their 2-D meaning (density n sigma^2, box the side of the square), area_fraction as
// another way to give the density, the 2-D lattices, and the 3-D-only keys refused by name.
SystemConfig read_disk_system(const Section& s, const toml::table* t, SystemConfig c) {
  c.dimension = 2;
  c.lattice = "hexagonal";
  const std::string only_smooth = " (dimension = 2 has smooth hard disks only)";
  for (const char* k : {"inertia_q", "rotational_temperature"}) {
    if (s.has(k)) {
      s.value_error(k, "is a parameter of rough spheres, which are not available in 2-D: remove " +
                           std::string(k) + only_smooth);
    }
  }
  for (const char* k : {"packing_fraction", "diameter_distribution", "growth_rate"}) {
    if (s.has(k)) {
      s.value_error(k, "is a parameter of size mixtures, which are not available in 2-D: remove " +
                           std::string(k) + only_smooth);
    }
  }
  if (auto m = s.string("model")) {
    if (*m != "smooth") {
      s.value_error("model", "is not available in 2-D: allowed value with dimension = 2: smooth" +
                                 only_smooth);
    }
  }
  // With init_file the disks come from the file (a 2-D extended XYZ: pbc="T T F", z = 0):
  // N and the density are then optional and must agree with it (resolve_initial_state).
  const bool from_file = c.init_file.has_value();
  if (auto n = s.integer("N")) {
    if (*n <= 0) s.range_error("N", "must be > 0 (the number of disks)");
    if (*n > kMaxParticles) s.range_error("N", "must be at most " + std::to_string(kMaxParticles));
    c.N = *n;
  } else if (!from_file) {
    throw ConfigError("system.N",
                      "config: system.N is required (the number of disks; with lattice "
                      "'hexagonal' N = M_x M_y with M_y even, e.g. 780 = 26 x 30)" +
                          location(t));
  }
  if (auto l = s.string("lattice")) {
    if (*l != "hexagonal" && *l != "square") {
      s.value_error("lattice",
                    "is not a 2-D lattice: allowed values with dimension = 2: "
                    "hexagonal, square" +
                        (*l == "fcc" ? std::string(" ('fcc' is the 3-D lattice)")
                                     : suggestion(*l, {"hexagonal", "square"})));
    }
    c.lattice = *l;
  }
  const int given = s.has("density") + s.has("box") + s.has("area_fraction");
  if (given > 1 || (given == 0 && !from_file)) {
    throw ConfigError(
        "system.density",
        "config: " +
            std::string(given == 0 ? "none of system.density, system.area_fraction and "
                                     "system.box is given"
                                   : "more than one of system.density, system.area_fraction "
                                     "and system.box is given") +
            "; give exactly one (dimension = 2: density = N / L^2, area_fraction = pi n / 4, box "
            "= L the side of the square)" +
            location(t));
  }
  const double n_max = 4 * kMaxAreaFraction / std::numbers::pi;
  const std::string range = "must be in (0, " + format_shortest(n_max) +
                            "] (area fraction pi n / 4 up to " + format_shortest(kMaxAreaFraction) +
                            ", below random close packing " + "of disks, 0.82)";
  if (auto phi = s.number("area_fraction")) {
    if (!(*phi > 0 && *phi <= kMaxAreaFraction)) {
      s.range_error("area_fraction", "must be in (0, " + format_shortest(kMaxAreaFraction) +
                                         "] (random close packing of disks is 0.82)");
    }
    c.density = 4 * *phi / std::numbers::pi;
  }
  if (auto n = s.number("density")) {
    if (!(*n > 0 && *n <= n_max)) s.range_error("density", range);
    c.density = *n;
  }
  if (auto L = s.number("box")) {
    if (*L <= 0) s.range_error("box", "must be > 0 (the side L of the square, in units of sigma)");
    const double n = c.N ? static_cast<double>(*c.N) / (*L * *L) : 0.0;
    if (!(n <= n_max)) {
      throw ConfigError("system.box", "config: system.box = " + show(*s.node("box")) +
                                          " with N = " + std::to_string(*c.N) + " gives density " +
                                          format_shortest(n) + " = N / L^2, which " + range +
                                          location(s.node("box")));
    }
    c.box = *L;
  }
  const double density = from_file   ? 0.0
                         : c.density ? *c.density
                                     : static_cast<double>(*c.N) / (*c.box * *c.box);
  const double L = from_file ? 0.0 : std::sqrt(static_cast<double>(*c.N) / density);
  if (from_file) {
    // No lattice: the state is the file's (checked for overlaps by the run).
  } else if (c.lattice == "hexagonal") {
    const auto m = hexagonal_cells(*c.N);
    if (!m) {
      throw ConfigError("system.N", "config: system.N = " + std::to_string(*c.N) +
                                        " is not valid for lattice 'hexagonal': it holds N = M_x "
                                        "M_y disks with M_y even and M_x >= 2 (an even N >= 4)" +
                                        location(s.node("N")));
    }
    if (!(hexagonal_nearest(m->first, m->second, L) > 1.0)) {
      throw ConfigError(
          "system.N",
          "config: system.N = " + std::to_string(*c.N) + " makes a " + std::to_string(m->first) +
              " x " + std::to_string(m->second) +
              " hexagonal lattice whose disks overlap at density " + format_shortest(density) +
              " (nearest distance " + format_shortest(hexagonal_nearest(m->first, m->second, L)) +
              " sigma): choose N = M_x M_y with M_y / M_x near 2 / sqrt(3) (e.g. 780 = 26 x 30), "
              "a lower density or lattice = \"square\"" +
              location(s.node("N")));
    }
  } else if (const auto m = square_cells(*c.N); !m || !(L / *m > 1.0)) {
    throw ConfigError("system.N",
                      "config: system.N = " + std::to_string(*c.N) +
                          (!m ? " is not valid for lattice 'square': it holds N = M^2 disks "
                                "(M >= 2), e.g. 400 or 900"
                              : " on a square lattice overlaps at density " +
                                    format_shortest(density) + " (a square lattice needs n < 1)") +
                          location(s.node("N")));
  }
  if (auto seed = s.integer("seed")) {
    if (*seed < 0) s.range_error("seed", "must be >= 0");
    c.seed = static_cast<std::uint64_t>(*seed);
  }
  if (auto T = s.number("temperature")) {
    if (*T <= 0) s.range_error("temperature", "must be > 0");
    c.temperature = *T;
  }
  return c;
}

// The outputs of a 2-D run: the H5MD trajectory (2-D layout, docs/two-dimensions.md) is off by
// default and written when asked for.
void check_disk_output(const toml::table& root, OutputConfig& out) {
  Section s(sub_table(root, "output"), "output");
  out.h5md = s.boolean("h5md").value_or(false);
}

// ---------------------------------------------------------------------------------------------

// The mixture keys (docs/mixtures.md): [[species]] or [system.diameter_distribution], the
// growth rate, and a density the Lubachevsky-Stillinger growth can reach.
void read_mixture(const toml::table& root, const Section& s, SystemConfig& c) {
  const toml::node* sp = root.get("species");
  const bool has_dist = s.has("diameter_distribution");
  if (!c.mixture()) {
    if (sp) {
      throw ConfigError("species",
                        "config: [[species]] tables describe a mixture, but "
                        "system.model = '" +
                            c.model + "' (set [system] model = \"mixture\" or remove them)" +
                            location(sp));
    }
    for (const char* k : {"diameter_distribution", "growth_rate"}) {
      if (s.has(k)) {
        s.value_error(k, "is a key of the mixture model, but system.model = '" + c.model +
                             "' (set model = \"mixture\" or remove " + k + ")");
      }
    }
    return;
  }
  if (c.init_file) {
    // The grains come from the file (docs/mixtures.md): its radius column (required; checked
    // when the run reads it), masses and species labels.
    if (sp || has_dist) {
      throw ConfigError(
          sp ? std::string("species") : std::string("system.diameter_distribution"),
          "config: " + std::string(sp ? "[[species]] tables" : "system.diameter_distribution") +
              " and system.init_file are both given: with init_file the grains "
              "(radius, masses, species_index columns) come from the file; remove "
              "one of them" +
              location(sp ? sp : s.node("diameter_distribution")));
    }
    if (c.packing_fraction) {
      s.value_error("packing_fraction",
                    "is not used with system.init_file (the file gives the box and the grains); "
                    "remove it");
    }
    if (s.has("lattice")) {
      s.value_error("lattice", "is not used by model = \"mixture\"; remove it");
    }
    if (auto g = s.number("growth_rate")) {
      if (!(*g > 0 && *g <= 1)) s.range_error("growth_rate", "must be in (0, 1]");
      c.growth_rate = *g;  // (not used: the state comes from the file)
    }
    return;
  }
  if (s.has("lattice")) {
    s.value_error("lattice",
                  "is not used by model = \"mixture\" (random placement and "
                  "Lubachevsky-Stillinger growth); remove it");
  }
  if (sp && has_dist) {
    throw ConfigError("species",
                      "config: both [[species]] and system.diameter_distribution are given; a "
                      "mixture has exactly one of them" +
                          location(sp));
  }
  if (!sp && !has_dist) {
    throw ConfigError("species",
                      "config: system.model = 'mixture' needs its grains: [[species]] tables "
                      "(diameter, mass, fraction) or a [system.diameter_distribution] table");
  }
  if (sp) {
    const toml::array* arr = sp->as_array();
    if (!arr || arr->empty()) {
      throw ConfigError("species",
                        "config: 'species' must be an array of tables: write [[species]] "
                        "before each species, got " +
                            show_typed(*sp) + location(sp));
    }
    double sum = 0;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = *arr->get(i);
      const std::string label = "species[" + std::to_string(i) + "]";
      if (!e.as_table()) {
        throw ConfigError(label, "config: " + label + " must be a table ([[species]]), got " +
                                     show_typed(e) + location(&e));
      }
      Section t(e.as_table(), label);
      t.check_keys(kSpeciesKeys, "[[species]]");
      SpeciesConfig x;
      const auto d = t.number("diameter");
      if (!d) {
        throw ConfigError(
            label + ".diameter",
            "config: " + label + ".diameter is required (a length > 0)" + location(&e));
      }
      if (!(*d > 0)) t.range_error("diameter", "must be > 0");
      x.diameter = *d;
      if (auto m = t.number("mass")) {
        if (!(*m > 0)) t.range_error("mass", "must be > 0");
        x.mass = *m;
      } else {
        x.mass = x.diameter * x.diameter * x.diameter;  // filled in for the effective config
      }
      const auto f = t.number("fraction");
      if (!f) {
        throw ConfigError(label + ".fraction",
                          "config: " + label +
                              ".fraction is required (the share of the N grains, in (0, 1])" +
                              location(&e));
      }
      if (!(*f > 0 && *f <= 1)) t.range_error("fraction", "must be in (0, 1]");
      x.fraction = *f;
      sum += *f;
      c.species.push_back(x);
    }
    if (std::fabs(sum - 1) > 1e-9) {
      throw ConfigError("species", "config: the species fractions sum to " + format_shortest(sum) +
                                       "; they must sum to 1" + location(sp));
    }
  } else {
    const toml::node* dn = s.node("diameter_distribution");
    if (!dn->as_table()) s.type_error("diameter_distribution", "a table");
    Section t(dn->as_table(), "system.diameter_distribution");
    t.check_keys(kDistributionKeys, "[system.diameter_distribution]");
    DiameterDistribution x;
    const auto kind = t.string("kind");
    if (!kind) {
      throw ConfigError("system.diameter_distribution.kind",
                        "config: system.diameter_distribution.kind is required: allowed values: "
                        "uniform, lognormal" +
                            location(dn));
    }
    if (*kind != "uniform" && *kind != "lognormal") {
      t.value_error("kind", "is not a distribution: allowed values: uniform, lognormal" +
                                suggestion(*kind, {"uniform", "lognormal"}));
    }
    x.kind = *kind;
    auto need = [&](const char* k, const char* what) {
      const auto v = t.number(k);
      if (!v) {
        throw ConfigError(t.key(k), "config: " + t.key(k) + " is required for kind = '" + x.kind +
                                        "' (" + what + ")" + location(dn));
      }
      return *v;
    };
    const std::vector<std::string> uniform_keys = {"min", "max"},
                                   lognormal_keys = {"median", "log_sd"};
    for (const auto& k : x.kind == "uniform" ? lognormal_keys : uniform_keys) {
      if (t.has(k)) {
        t.value_error(k, "is not a parameter of kind = '" + x.kind +
                             "' (uniform: min, max; "
                             "lognormal: median, log_sd)");
      }
    }
    if (x.kind == "uniform") {
      x.min = need("min", "the smallest diameter, > 0");
      x.max = need("max", "the largest diameter, > min");
      if (!(x.min > 0)) t.range_error("min", "must be > 0");
      if (!(x.max > x.min)) t.range_error("max", "must be > min = " + format_shortest(x.min));
    } else {
      x.median = need("median", "the median diameter, > 0");
      x.log_sd = need("log_sd", "the standard deviation of ln d, in (0, 0.5]");
      if (!(x.median > 0)) t.range_error("median", "must be > 0");
      // (0.5: sizes within a factor e^3 = 20 of each other after the 3-sigma truncation; the
      // cell grid is sized for the largest, so a wider spread costs ever more pair tests.)
      if (!(x.log_sd > 0 && x.log_sd <= 0.5)) {
        t.range_error("log_sd", "must be in (0, 0.5] (the sizes then span at most a factor 20)");
      }
    }
    if (auto e = t.number("mass_exponent")) {
      if (!(*e >= 0 && *e <= 6)) t.range_error("mass_exponent", "must be in [0, 6]");
      x.mass_exponent = *e;
    }
    c.diameter_distribution = x;
  }
  if (auto g = s.number("growth_rate")) {
    if (!(*g > 0 && *g <= 1)) {
      s.range_error("growth_rate",
                    "must be in (0, 1] (relative growth of the diameters per unit time at "
                    "T = 1; slower is closer to equilibrium)");
    }
    c.growth_rate = *g;
  }
  // The packing fraction asked for, however given, must be one the growth reaches.
  if (c.N) {
    const double cube = mixture_mean_cube(c);
    const double N = static_cast<double>(*c.N);
    std::string key = "packing_fraction";
    double phi = 0;
    if (c.packing_fraction) {
      phi = *c.packing_fraction;
    } else if (c.density) {
      key = "density";
      phi = M_PI / 6 * *c.density * cube;
    } else if (c.box) {
      key = "box";
      phi = M_PI / 6 * N * cube / (*c.box * *c.box * *c.box);
    }
    if (!(phi > 0)) s.range_error(key, "must be > 0");
    if (phi > kMaxGrowthPacking) {
      s.range_error(key, "gives the packing fraction " + format_shortest(phi) +
                             ", which the Lubachevsky-Stillinger growth cannot reach: the packing "
                             "fraction of a mixture must be in (0, " +
                             format_shortest(kMaxGrowthPacking) + "]");
    }
  }
}

SystemConfig read_system(const toml::table& root, const std::filesystem::path& base_dir) {
  const toml::table* t = sub_table(root, "system");
  Section s(t, "system");
  s.check_keys(kSystemKeys, "[system]");
  SystemConfig c;
  if (auto f = s.string("init_file")) {
    if (f->empty()) s.value_error("init_file", "is not allowed: give the path of an XYZ file");
    std::filesystem::path p(*f);
    if (p.is_relative() && !base_dir.empty()) p = (base_dir / p).lexically_normal();
    c.init_file = p.string();
  }
  const bool from_file = c.init_file.has_value();
  if (auto d = s.integer("dimension")) {
    if (*d != 2 && *d != 3) {
      s.value_error("dimension",
                    "is not supported: allowed values: 2 (hard disks), 3 (hard spheres, the "
                    "default)");
    }
    if (*d == 2) {
      if (const toml::node* sp = root.get("species")) {
        throw ConfigError("species",
                          "config: [[species]] tables describe a size mixture, which is not "
                          "available with dimension = 2 (smooth hard disks only): remove them" +
                              location(sp));
      }
      return read_disk_system(s, t, c);
    }
  }
  if (s.has("area_fraction")) {
    s.value_error("area_fraction",
                  "is a key of 2-D runs (hard disks): set dimension = 2, or give the 3-D number "
                  "density with density = N / L^3");
  }
  // Mixtures place their grains at random (no lattice) and may give a packing fraction instead.
  const bool mixture = s.string("model") == std::optional<std::string>("mixture");
  if (s.has("packing_fraction") && !mixture) {
    s.value_error("packing_fraction",
                  "is a key of the mixture model (set [system] model = \"mixture\"); for "
                  "identical spheres give density = 6 phi / pi");
  }
  c.packing_fraction = s.number("packing_fraction");

  if (auto n = s.integer("N")) {
    if (*n <= 0) s.range_error("N", "must be > 0 (the number of grains)");
    if (*n > kMaxParticles) s.range_error("N", "must be at most " + std::to_string(kMaxParticles));
    c.N = *n;
  } else if (!from_file) {
    throw ConfigError("system.N",
                      "config: system.N is required (the number of grains, an "
                      "integer > 0; 4 M^3 for an fcc lattice, e.g. 500 or 13500)" +
                          location(t));
  }
  if (auto l = s.string("lattice")) {
    if (*l == "hexagonal" || *l == "square") {
      s.value_error("lattice",
                    "is a 2-D lattice: allowed values with dimension = 3: 'fcc' (set "
                    "dimension = 2 for hard disks on a " +
                        *l + " lattice)");
    }
    if (*l != "fcc") s.value_error("lattice", "is not supported: allowed values: 'fcc'");
    c.lattice = *l;
  }
  c.density = s.number("density");
  c.box = s.number("box");
  if ((c.density || c.box) && c.packing_fraction) {
    throw ConfigError("system.packing_fraction",
                      "config: system.packing_fraction and system." +
                          std::string(c.density ? "density" : "box") +
                          " are both given; give exactly one of density (N / L^3), box and "
                          "packing_fraction" +
                          location(s.node("packing_fraction")));
  }
  if (c.density && c.box) {
    throw ConfigError("system.density",
                      "config: system.density and system.box are both given; give exactly one "
                      "(box = L is the cube side, density = N / L^3)" +
                          location(s.node("box")));
  }
  if (!c.density && !c.box && !c.packing_fraction && !from_file) {
    throw ConfigError("system.density",
                      "config: neither system.density nor system.box is given; give exactly one "
                      "(e.g. density = 0.25)" +
                          location(t));
  }
  if (c.density && !mixture && !granshear::density_allowed(*c.density)) {
    s.range_error("density", "must be in (0, " + format_shortest(kMaxDensity) + "]",
                  *c.density > kMaxDensity
                      ? ": beyond random close packing" + density_limit_note(*c.density)
                      : "");
  }
  if (c.box) {
    if (*c.box <= 0) s.range_error("box", "must be > 0 (the cube side L in units of sigma)");
    if (c.N && !mixture) {
      const double n = static_cast<double>(*c.N) / (*c.box * *c.box * *c.box);
      if (n > kMaxDensity) {
        throw ConfigError(
            "system.box",
            "config: system.box = " + show(*s.node("box")) + " with N = " + std::to_string(*c.N) +
                " gives density " + format_shortest(n) +
                ", beyond random close packing: the density N / L^3 must be at "
                "most " +
                format_shortest(kMaxDensity) + density_limit_note(n) + location(s.node("box")));
      }
    }
  }
  if (!from_file && !mixture && c.lattice == "fcc" && c.N && !is_fcc_number(*c.N)) {
    throw ConfigError("system.N", "config: system.N = " + std::to_string(*c.N) +
                                      " is not valid for lattice 'fcc': an fcc lattice holds N = "
                                      "4 M^3 grains; " +
                                      fcc_message(*c.N) + location(s.node("N")));
  }
  if (auto seed = s.integer("seed")) {
    if (*seed < 0) s.range_error("seed", "must be >= 0");
    c.seed = static_cast<std::uint64_t>(*seed);
  }
  if (auto T = s.number("temperature")) {
    if (*T <= 0) s.range_error("temperature", "must be > 0");
    c.temperature = *T;
  }
  if (auto m = s.string("model")) {
    if (std::find(kModels.begin(), kModels.end(), *m) == kModels.end()) {
      s.value_error("model", "is not a grain model: allowed values: smooth, rough, mixture" +
                                 suggestion(*m, kModels));
    }
    c.model = *m;
  }
  // The rough-sphere keys need the rough model.
  for (const char* k : {"inertia_q", "rotational_temperature"}) {
    if (s.has(k) && !c.rough()) {
      s.value_error(k, "is a parameter of the rough-sphere model, but system.model = '" + c.model +
                           "' (set model = \"rough\" or remove " + k + ")");
    }
  }
  if (auto q = s.number("inertia_q")) {
    if (!RoughSpheres::q_allowed(*q)) {
      s.range_error("inertia_q",
                    "must be in (0, 2/3] (I = q m sigma^2 / 4: 2/5 for a solid "
                    "sphere, 2/3 for a thin shell)");
    }
    c.inertia_q = *q;
  }
  if (auto T = s.number("rotational_temperature")) {
    if (*T < 0) s.range_error("rotational_temperature", "must be >= 0");
    c.rotational_temperature = *T;
  }
  // Filled in, so that the effective configuration reads back equal.
  if (c.rough() && !c.rotational_temperature) c.rotational_temperature = c.temperature;
  read_mixture(root, s, c);
  return c;
}

// The stage's collision rule (rules/registry.hpp): `rule` names it (default "tc" when tc > 0,
// else "constant"); its parameters are stage keys (alpha and tc as read above, the others read
// here with the rule's defaults). A parameter of another rule is refused.
void read_rule(const Section& s, StageConfig& c) {
  std::vector<std::string> names;
  for (const auto n : Rules::names()) names.emplace_back(n);
  c.rule = c.tc > 0 ? "tc" : "constant";
  if (auto r = s.string("rule")) {
    if (std::find(names.begin(), names.end(), *r) == names.end()) {
      s.value_error("rule", "is not a collision rule: allowed values: " + join(names) +
                                suggestion(*r, names));
    }
    c.rule = *r;
  }
  std::optional<AnyRule> rule = Rules::make(c.rule);
  std::visit(
      [&](auto& r) {
        using R = std::decay_t<decltype(r)>;
        const auto params = R::parameters();
        auto has = [&](std::string_view key) {
          return std::any_of(params.begin(), params.end(),
                             [&](const auto& p) { return p.key == key; });
        };
        // tc > 0 switches the TC model on: it cannot go with another rule.
        if (c.tc > 0 && !has("tc")) {
          s.value_error("tc", "turns on the TC model (rule 'tc'), but " + s.key("rule") + " = '" +
                                  c.rule + "': remove tc or set it to 0");
        }
        if constexpr (!R::constant_restitution) {
          if (c.shear_rate.energy_balance) {
            s.value_error("shear_rate", "is not allowed with rule '" + c.rule +
                                            "': the energy balance of the theory assumes one "
                                            "alpha for every collision; give a number");
          }
        }
        // The parameters of other rules.
        Rules::for_each([&](auto other) {
          using O = typename decltype(other)::type;
          for (const auto& p : O::parameters()) {
            if (p.key == "alpha" || p.key == "tc" || has(p.key) || !s.has(p.key)) continue;
            s.value_error(p.key, "is a parameter of rule '" + std::string(O::name) +
                                     "', but this stage's rule is '" + c.rule + "' (set rule = \"" +
                                     std::string(O::name) + "\" or remove " + std::string(p.key) +
                                     ")");
          }
        });
        for (const auto& p : params) {
          if (p.key == "alpha") {
            r.*p.member = c.alpha;
          } else if (p.key == "tc") {
            if (!p.allows(c.tc)) {
              if (s.has("tc")) s.range_error("tc", p.allowed() + " with rule '" + c.rule + "'");
              throw ConfigError(s.key("tc"), "config: " + s.key("rule") + " = '" + c.rule +
                                                 "' needs " + s.key("tc") + " (" + p.allowed() +
                                                 ")" + location(s.node("rule")));
            }
            r.*p.member = c.tc;
          } else {
            if (auto v = s.number(p.key)) {
              if (!p.allows(*v)) s.range_error(p.key, p.allowed());
              r.*p.member = *v;
            }
            c.rule_parameters[std::string(p.key)] = r.*p.member;
          }
        }
        if constexpr (requires { r.problem(); }) {
          if (const auto bad = r.problem()) {
            const std::string key(bad->first);
            if (s.has(key)) s.range_error(key, bad->second);
            throw ConfigError(s.key(key), "config: " + s.key(key) + " = " +
                                              format_shortest(c.rule_parameters[key]) +
                                              " (the default) is out of range: " + bad->second +
                                              "; give " + s.key(key) + location(s.node("rule")));
          }
        }
      },
      *rule);
}

StageConfig read_stage(const toml::table* t, std::size_t index, const toml::node* where,
                       const SystemConfig& system) {
  const std::string label = stage_label(index, t);
  Section s(t, label);
  s.check_keys(kStageKeys, "[[stage]]");
  StageConfig c;
  c.name = "stage" + std::to_string(index);
  if (auto n = s.string("name")) {
    if (!valid_stage_name(*n)) {
      s.value_error("name",
                    "is not allowed: a stage name is 1-64 letters, digits, '_' or '-', "
                    "and not only digits");
    }
    c.name = *n;
  }
  if (auto a = s.number("alpha")) {
    if (*a <= 0 || *a > 1) s.range_error("alpha", "must be in (0, 1]");
    c.alpha = *a;
  }
  if (const toml::node* n = s.node("shear_rate")) {
    if (auto str = n->as_string()) {
      if (str->get() != "energy-balance") {
        s.value_error("shear_rate",
                      "is not allowed: must be a finite number or the string \"energy-balance\"");
      }
      c.shear_rate = ShearRate::balance();
    } else if (n->is_integer() || n->is_floating_point()) {
      c.shear_rate = ShearRate::fixed(*s.number("shear_rate"));
    } else {
      s.type_error("shear_rate", "a finite number or the string \"energy-balance\"");
    }
  }
  c.collisions = s.count("collisions", false);
  if (auto tm = s.number("time")) {
    if (*tm <= 0) s.range_error("time", "must be > 0");
    c.time = *tm;
  }
  if (c.collisions && c.time) {
    throw ConfigError(label + ".time", "config: " + label +
                                           " gives both collisions and time; give exactly one "
                                           "(how long the stage runs)" +
                                           location(s.node("time")));
  }
  if (!c.collisions && !c.time) {
    throw ConfigError(label + ".collisions",
                      "config: " + label +
                          " gives neither collisions nor time; give exactly one (how long the "
                          "stage runs, e.g. collisions = 5e7)" +
                          location(where));
  }
  if (auto tc = s.number("tc")) {
    if (*tc < 0) s.range_error("tc", "must be >= 0 (0 turns the TC model off)");
    c.tc = *tc;
  }
  read_rule(s, c);
  if (s.has("beta") && !system.rough()) {
    s.value_error("beta", "is the tangential restitution of rough spheres, but system.model = '" +
                              system.model + "' (set [system] model = \"rough\" or remove beta)");
  }
  if (auto b = s.number("beta")) {
    if (!RoughSpheres::beta_allowed(*b)) {
      s.range_error("beta", "must be in [-1, 1] (-1 smooth, +1 perfectly rough)");
    }
    c.beta = *b;
  }
  if (system.mixture() && c.shear_rate.energy_balance) {
    s.value_error("shear_rate",
                  "is not allowed with system.model = 'mixture': the theory's energy balance is "
                  "that of identical spheres; give a number");
  }
  if (system.rough() && c.shear_rate.energy_balance) {
    s.value_error("shear_rate",
                  "is not allowed with system.model = 'rough': the theory's energy balance is "
                  "that of smooth spheres; give a number");
  }
  return c;
}

std::vector<StageConfig> read_stages(const toml::table& root, const SystemConfig& system) {
  const toml::node* n = root.get("stage");
  if (!n) {
    throw ConfigError("stage",
                      "config: no [[stage]] given; at least one stage is required, e.g.\n"
                      "  [[stage]]\n  name = \"equilibrate\"\n  alpha = 1.0\n"
                      "  collisions = 5e7");
  }
  const toml::array* arr = n->as_array();
  if (!arr) {
    throw ConfigError("stage",
                      "config: 'stage' must be an array of tables: write [[stage]] "
                      "(double brackets) before each stage, got " +
                          show_typed(*n) + location(n));
  }
  if (arr->empty()) {
    throw ConfigError("stage",
                      "config: no [[stage]] given; at least one stage is required" + location(n));
  }
  std::vector<StageConfig> stages;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    const toml::table* t = e.as_table();
    if (!t) {
      throw ConfigError("stage[" + std::to_string(i) + "]",
                        "config: stage[" + std::to_string(i) +
                            "] must be a table ([[stage]]), got " + show_typed(e) + location(&e));
    }
    stages.push_back(read_stage(t, i, &e, system));
  }
  for (std::size_t i = 0; i < stages.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (stages[i].name == stages[j].name) {
        const toml::node* where = arr->get(i)->as_table()->get("name");
        throw ConfigError("stage[" + std::to_string(i) + "].name",
                          "config: duplicate stage name '" + stages[i].name + "': stage[" +
                              std::to_string(j) + "] and stage[" + std::to_string(i) +
                              "] (stage names must be unique; an unnamed stage is called "
                              "stage<index>)" +
                              location(where ? where : arr->get(i)));
      }
    }
  }
  return stages;
}

OutputConfig read_output(const toml::table& root) {
  const toml::table* t = sub_table(root, "output");
  Section s(t, "output");
  s.check_keys(kOutputKeys, "[output]");
  OutputConfig c;
  if (s.has("every_collisions") && s.has("every_time")) {
    throw ConfigError("output.every_time",
                      "config: output.every_collisions and output.every_time are both given; "
                      "give at most one (sample by collisions or by simulation time)" +
                          location(s.node("every_time")));
  }
  if (auto v = s.count("every_collisions", false)) c.every_collisions = *v;
  if (auto v = s.number("every_time")) {
    if (*v <= 0) s.range_error("every_time", "must be > 0");
    c.every_time = *v;
  }
  if (auto v = s.count("snapshot_every_collisions", true)) c.snapshot_every_collisions = *v;
  c.trajectory_every_collisions = c.snapshot_every_collisions;
  if (auto v = s.count("trajectory_every_collisions", true)) c.trajectory_every_collisions = *v;
  if (auto v = s.count("checkpoint_every_collisions", true)) c.checkpoint_every_collisions = *v;
  for (const char* k : {"profile_bins", "local_flow_bins"}) {
    if (auto v = s.integer(k)) {
      if (*v < 1 || *v > kMaxBins) {
        s.range_error(k, "must be an integer in [1, " + std::to_string(kMaxBins) + "]");
      }
      (std::string_view(k) == "profile_bins" ? c.profile_bins : c.local_flow_bins) =
          static_cast<int>(*v);
    }
  }
  if (const toml::node* n = s.node("modes")) {
    const toml::array* arr = n->as_array();
    if (!arr) s.type_error("modes", "an array of positive integers, e.g. [1, 2, 3]");
    if (arr->empty()) {
      s.value_error("modes", "is not allowed: give at least one wavenumber m (k = 2 pi m / L)");
    }
    c.modes.clear();
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const std::string key = "output.modes[" + std::to_string(i) + "]";
      const toml::node& e = *arr->get(i);
      std::optional<std::int64_t> m;
      if (e.is_integer()) {
        m = e.as_integer()->get();
      } else if (e.is_floating_point() && std::isfinite(e.as_floating_point()->get()) &&
                 std::floor(e.as_floating_point()->get()) == e.as_floating_point()->get()) {
        m = static_cast<std::int64_t>(e.as_floating_point()->get());
      }
      if (!m) {
        throw ConfigError(key, "config: " + key + " must be a positive integer, got " +
                                   show_typed(e) + location(n));
      }
      if (*m < 1 || *m > kMaxBins) {
        throw ConfigError(key, "config: " + key + " = " + show(e) +
                                   " is out of range: must be a positive integer (the wavenumber "
                                   "m of k = 2 pi m / L)" +
                                   location(n));
      }
      if (std::find(c.modes.begin(), c.modes.end(), *m) != c.modes.end()) {
        throw ConfigError(key,
                          "config: " + key + " = " + show(e) + " repeats a mode" + location(n));
      }
      c.modes.push_back(static_cast<int>(*m));
    }
  }
  if (auto v = s.boolean("xyz")) c.xyz = *v;
  if (auto v = s.boolean("h5md")) c.h5md = *v;
  return c;
}

EngineConfig read_engine(const toml::table& root, const SystemConfig& sys) {
  const toml::table* t = sub_table(root, "engine");
  Section s(t, "engine");
  s.check_keys(kEngineKeys, "[engine]");
  EngineConfig c;
  c.rebase_every_collisions = s.count("rebase_every_collisions", false);
  if (auto v = s.string("cell_scheme")) {
    if (*v != "cells") s.value_error("cell_scheme", "is not supported: allowed values: 'cells'");
    c.cell_scheme = *v;
  }
  if (auto v = s.string("neighbour_shells")) {
    if (*v != "auto" && *v != "on" && *v != "off") {
      s.value_error("neighbour_shells", "is not allowed: allowed values: 'auto', 'on', 'off'");
    }
    // The neighbour-shell engine is for 3-D spheres of one size (docs/engine.md).
    if (*v == "on" && (sys.dimension != 3 || sys.model != "smooth")) {
      s.value_error("neighbour_shells",
                    "is not available for " +
                        std::string(sys.dimension != 3 ? "hard disks (dimension = 2)"
                                    : sys.rough()      ? "rough spheres (model = \"rough\")"
                                                       : "size mixtures (model = \"mixture\")") +
                        ": granshear run has the neighbour-shell engine for smooth 3-D "
                        "spheres of one size only; allowed values here: 'auto', 'off'");
    }
    c.neighbour_shells = *v;
  }
  if (auto v = s.number("shell_skin")) {
    if (!(*v > 0 && *v <= 0.5)) s.range_error("shell_skin", "allowed (0, 0.5] (in sigma)");
    c.shell_skin = *v;
  }
  return c;
}

std::map<std::string, std::string> read_meta(const toml::table& root) {
  std::map<std::string, std::string> meta;
  const toml::table* t = sub_table(root, "meta");
  if (!t) return meta;
  for (const auto& [k, v] : *t) {
    if (auto s = v.as_string()) {
      meta[std::string(k.str())] = s->get();
    } else if (auto i = v.as_integer()) {
      meta[std::string(k.str())] = std::to_string(i->get());
    } else {
      meta[std::string(k.str())] = show(v);
    }
  }
  return meta;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

double RunConfig::box_length() const {
  if (system.box) return *system.box;
  if (system.density && system.N && system.dimension == 2) {
    return std::sqrt(static_cast<double>(*system.N) / *system.density);
  }
  if (system.density && system.N) {
    return std::cbrt(static_cast<double>(*system.N) / *system.density);
  }
  throw ConfigError("system.box",
                    "config: the box size is not known yet (system.init_file: call "
                    "resolve_initial_state first)");
}

AnyRule stage_rule(const StageConfig& st) {
  const std::string name = st.rule.empty() ? (st.tc > 0 ? "tc" : "constant") : st.rule;
  std::optional<AnyRule> rule = Rules::make(name);
  if (!rule)
    throw std::invalid_argument("stage '" + st.name + "': no collision rule '" + name + "'");
  std::visit(
      [&](auto& r) {
        for (const auto& p : std::decay_t<decltype(r)>::parameters()) {
          if (p.key == "alpha") {
            r.*p.member = st.alpha;
          } else if (p.key == "tc") {
            r.*p.member = st.tc;
          } else if (auto it = st.rule_parameters.find(std::string(p.key));
                     it != st.rule_parameters.end()) {
            r.*p.member = it->second;
          }
        }
        for (const auto& entry : st.rule_parameters) {
          // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
          const auto& k = entry.first;
          const auto ps = std::decay_t<decltype(r)>::parameters();
          if (std::none_of(ps.begin(), ps.end(), [&](const auto& p) { return p.key == k; })) {
            throw std::invalid_argument("stage '" + st.name + "': rule '" + name +
                                        "' has no parameter '" + k + "'");
          }
        }
      },
      *rule);
  return *rule;
}

double mixture_mean_cube(const SystemConfig& system) {
  if (!system.species.empty()) {
    double m = 0;
    for (const auto& x : system.species) m += x.fraction * std::pow(x.diameter, 3);
    return m;
  }
  if (!system.diameter_distribution) return 1.0;
  const DiameterDistribution& d = *system.diameter_distribution;
  if (d.kind == "uniform") {
    return (std::pow(d.max, 4) - std::pow(d.min, 4)) / (4 * (d.max - d.min));
  }
  // Truncated lognormal: <d^3> over z = ln(d / median) / log_sd in [-3, 3] (Simpson's rule).
  const int n = 600;
  double num = 0, den = 0;
  for (int k = 0; k <= n; ++k) {
    const double z = -3 + 6.0 * k / n;
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    const double p = std::exp(-0.5 * z * z);
    num += w * p * std::pow(d.median * std::exp(d.log_sd * z), 3);
    den += w * p;
  }
  return num / den;
}

MixtureGrains mixture_grains(const SystemConfig& system) {
  if (!system.mixture() || !system.N) {
    throw std::invalid_argument("mixture_grains: not a mixture configuration with N");
  }
  const std::size_t N = static_cast<std::size_t>(*system.N);
  MixtureGrains g;
  if (!system.species.empty()) {
    // N_s = floor(f_s N), then the largest remainders get one more.
    const std::size_t S = system.species.size();
    std::vector<std::size_t> count(S);
    std::vector<std::pair<double, std::size_t>> rest;
    std::size_t total = 0;
    for (std::size_t k = 0; k < S; ++k) {
      const double x = system.species[k].fraction * static_cast<double>(N);
      count[k] = static_cast<std::size_t>(std::floor(x));
      total += count[k];
      rest.emplace_back(-(x - std::floor(x)), k);
    }
    std::sort(rest.begin(), rest.end());
    for (std::size_t k = 0; total < N; ++k, ++total) ++count[rest[k % S].second];
    for (std::size_t k = 0; k < S; ++k) {
      for (std::size_t i = 0; i < count[k]; ++i) {
        g.diameter.push_back(system.species[k].diameter);
        g.mass.push_back(system.species[k].mass_value());
        g.species.push_back(static_cast<std::int32_t>(k));
      }
    }
    return g;
  }
  const DiameterDistribution& d = *system.diameter_distribution;
  Rng rng(system.seed ^ 0x6d697874757265ull);  // a stream of its own ("mixture")
  for (std::size_t i = 0; i < N; ++i) {
    double x;
    if (d.kind == "uniform") {
      x = d.min + (d.max - d.min) * rng.uniform();
    } else {
      double z;
      do {
        z = rng.normal();
      } while (std::fabs(z) > 3);
      x = d.median * std::exp(d.log_sd * z);
    }
    g.diameter.push_back(x);
    g.mass.push_back(std::pow(x, d.mass_exponent));
    g.species.push_back(-1);
  }
  return g;
}

RoughSpheres stage_rough_model(const SystemConfig& system, const StageConfig& stage) {
  return RoughSpheres{stage.beta, system.inertia_q};
}

std::optional<std::size_t> RunConfig::find_stage(std::string_view name) const {
  for (std::size_t i = 0; i < stages.size(); ++i) {
    if (stages[i].name == name) return i;
  }
  return std::nullopt;
}

void apply_override(toml::table& root, std::string_view assignment) {
  const std::string text(assignment);
  const auto bad = [&](const std::string& why) {
    return ConfigError("", "config: bad override '" + text + "': " + why);
  };
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) {
    throw bad(
        "expected key=value (e.g. system.N=500, stage.production.alpha=0.6, "
        "stage.1.alpha=0.6)");
  }
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string key = trim(text.substr(0, eq));
  const std::string value_text = trim(text.substr(eq + 1));
  if (key.empty()) throw bad("the key is empty (expected key=value)");
  if (value_text.empty()) throw bad("the value is empty (expected key=value)");

  std::vector<std::string> seg;
  for (std::size_t pos = 0;;) {
    const std::size_t d = key.find('.', pos);
    seg.push_back(key.substr(pos, d == std::string::npos ? std::string::npos : d - pos));
    if (d == std::string::npos) break;
    pos = d + 1;
  }
  for (const auto& s : seg) {
    if (s.empty()) throw bad("malformed key '" + key + "'");
  }

  // The value, parsed as TOML with a bare word taken as a string.
  const std::string source = "--set " + text;
  toml::table parsed;
  bool ok = false;
  std::string parse_problem;
  try {
    parsed = toml::parse(std::string_view("v = " + value_text), std::string_view(source));
    ok = parsed.size() == 1 && parsed.contains("v");
    if (!ok) parse_problem = "more than one value";
  } catch (const toml::parse_error& e) {
    parse_problem = std::string(e.description());
  }
  std::optional<toml::node*> value_node;
  toml::value<std::string> bare_value{""};
  if (ok) {
    value_node = parsed.get("v");
  } else if (is_bare_word(value_text)) {
    bare_value = toml::value<std::string>(value_text);
    value_node = &bare_value;
  } else {
    throw bad("the value '" + value_text + "' is not a TOML value (" + parse_problem +
              "); quote strings, e.g. stage.0.name=\"warm-up\"");
  }

  const std::string& section = seg[0];
  toml::table* target = nullptr;
  std::string leaf;
  if (section == "system" || section == "output" || section == "engine") {
    if (seg.size() != 2) throw bad("expected " + section + ".<key>=value");
    leaf = seg[1];
    const auto& allowed = section == "system"   ? kSystemKeys
                          : section == "output" ? kOutputKeys
                                                : kEngineKeys;
    if (std::find(allowed.begin(), allowed.end(), leaf) == allowed.end()) {
      unknown_key(section + "." + leaf, "[" + section + "]", leaf, allowed,
                  " (from " + source + ")");
    }
    toml::node* sec = root.get(section);
    if (!sec) {
      root.insert(section, toml::table{});
      sec = root.get(section);
    }
    target = sec->as_table();
    if (!target) throw bad("'" + section + "' in the configuration is not a table");
  } else if (section == "stage") {
    if (seg.size() != 3) {
      throw bad(
          "expected stage.<name or 0-based index>.<key>=value, e.g. stage.production."
          "alpha=0.6 or stage.1.alpha=0.6");
    }
    toml::array* stages = root.get("stage") ? root.get("stage")->as_array() : nullptr;
    if (!stages || stages->empty()) throw bad("the configuration has no [[stage]] to override");
    const std::string& sel = seg[1];
    std::optional<std::size_t> index;
    std::string listing;
    for (std::size_t i = 0; i < stages->size(); ++i) {
      const toml::table* t = stages->get(i)->as_table();
      std::string name = "stage" + std::to_string(i);
      if (t && t->get("name") && t->get("name")->is_string()) {
        name = t->get("name")->as_string()->get();
      }
      listing += (i ? ", " : "") + std::to_string(i) + " '" + name + "'";
      if (!all_digits(sel) && name == sel && !index) index = i;
    }
    if (all_digits(sel)) {
      const auto i = parse_int<std::size_t>(sel);
      if (!i || *i >= stages->size()) {
        throw bad("there is no stage " + sel + " (indices start at 0; the stages are " + listing +
                  ")");
      }
      index = *i;
    }
    if (!index) throw bad("there is no stage named '" + sel + "' (the stages are " + listing + ")");
    target = stages->get(*index)->as_table();
    if (!target) throw bad("stage " + sel + " is not a table");
    leaf = seg[2];
    if (std::find(kStageKeys.begin(), kStageKeys.end(), leaf) == kStageKeys.end()) {
      unknown_key(stage_label(*index, target) + "." + leaf, "[[stage]]", leaf, kStageKeys,
                  " (from " + source + ")");
    }
  } else {
    throw ConfigError(key, "config: bad override '" + text + "': unknown section '" + section +
                               "'; allowed: system.<key>, stage.<name or index>.<key>, "
                               "output.<key>, engine.<key>" +
                               suggestion(section, {"system", "stage", "output", "engine"}));
  }
  target->insert_or_assign(leaf, std::move(**value_node));
}

RunConfig config_from_table(const toml::table& root, std::string_view source_name,
                            const std::filesystem::path& base_dir) {
  for (const auto& [k, v] : root) {
    const std::string_view ks = k.str();
    if (std::find(kTopKeys.begin(), kTopKeys.end(), ks) == kTopKeys.end()) {
      throw ConfigError(std::string(ks), "config: unknown key '" + std::string(ks) +
                                             "'; allowed top-level keys: " + join(kTopKeys) +
                                             suggestion(ks, kTopKeys) + location(&v));
    }
  }
  RunConfig c;
  c.source = std::string(source_name);
  c.system = read_system(root, base_dir);
  c.stages = read_stages(root, c.system);
  c.output = read_output(root);
  if (c.system.dimension == 2) check_disk_output(root, c.output);
  c.engine = read_engine(root, c.system);
  c.meta = read_meta(root);
  return c;
}

RunConfig parse_config(std::string_view toml_text, const std::vector<std::string>& overrides,
                       std::string_view source_name, const std::filesystem::path& base_dir) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError("", "config: " + std::string(source_name) + ":" + std::to_string(b.line) +
                              ":" + std::to_string(b.column) +
                              ": syntax error: " + std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(root, o);
  return config_from_table(root, source_name, base_dir);
}

RunConfig load_config(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const IoError& e) {
    throw ConfigError("", std::string("config: ") + e.what());
  }
  auto base = path.parent_path();
  if (base.empty()) base = ".";
  return parse_config(text, overrides, path.string(), base);
}

namespace {

// x written with 6 significant digits reads back as x.
bool short_form_exact(double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 6);
  double back = 0;
  std::from_chars(buf, res.ptr, back);
  return back == x || !std::isfinite(x);
}

bool floats_short_form_exact(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return short_form_exact(f->get());
  if (const auto* a = n.as_array()) {
    for (const toml::node& e : *a) {
      if (!floats_short_form_exact(e)) return false;
    }
  }
  return true;
}

}  // namespace

std::string toml_line(const toml::table& single_entry) {
  auto flags = toml::format_flags::allow_unicode_strings;
  bool relaxed = true;
  for (const auto& [key, value] : single_entry) relaxed = relaxed && floats_short_form_exact(value);
  if (relaxed) flags |= toml::format_flags::relaxed_float_precision;
  std::ostringstream o;
  o << toml::toml_formatter(single_entry, flags);
  return o.str() + "\n";
}

std::string to_toml(const RunConfig& c, const std::map<std::string, std::string>& extra) {
  std::string o;
  // Counts are at most kMaxCount (validated), within TOML's 64-bit signed integers.
  auto cnt = [](std::uint64_t n) { return static_cast<std::int64_t>(n); };

  o += "# granshear effective configuration: every key with its value in force\n";
  o += "# (defaults filled in). Run it again, from the directory holding this file, with\n";
  o += "#   granshear run <this file's name> --out ../NEWDIR\n";
  o += "# (a new run beside this one; to continue the run whose config.toml this is instead:\n";
  o += "#   granshear run --resume .)\n\n";
  o += "[meta]\n";
  o += toml_line("version", std::string(kVersion));
  o += toml_line("git_describe", std::string(kGitDescribe));
  o += toml_line("seed", cnt(c.system.seed));
  for (const auto& [k, v] : extra) {
    if (k == "version" || k == "git_describe" || k == "seed") {
      throw std::invalid_argument("to_toml: meta key '" + k + "' is reserved");
    }
    o += toml_line(k, v);
  }

  o += "\n[system]\n";
  if (c.system.dimension != 3) o += toml_line("dimension", std::int64_t{c.system.dimension});
  if (c.system.N) o += toml_line("N", std::int64_t{*c.system.N});
  if (c.system.density) o += toml_line("density", *c.system.density);
  if (c.system.box) o += toml_line("box", *c.system.box);
  if (!c.system.mixture()) o += toml_line("lattice", c.system.lattice);
  o += toml_line("seed", cnt(c.system.seed));
  o += toml_line("temperature", c.system.temperature);
  if (c.system.init_file) o += toml_line("init_file", *c.system.init_file);
  if (c.system.rough()) {  // (smooth configurations are written as before the key existed)
    o += toml_line("model", c.system.model);
    o += toml_line("inertia_q", c.system.inertia_q);
    o += toml_line("rotational_temperature", c.system.initial_rotational_temperature());
  }
  if (c.system.mixture()) {
    o += toml_line("model", c.system.model);
    if (c.system.packing_fraction) o += toml_line("packing_fraction", *c.system.packing_fraction);
    o += toml_line("growth_rate", c.system.growth_rate);
    if (const auto& d = c.system.diameter_distribution) {
      o += "\n[system.diameter_distribution]\n";
      o += toml_line("kind", d->kind);
      if (d->kind == "uniform") {
        o += toml_line("min", d->min);
        o += toml_line("max", d->max);
      } else {
        o += toml_line("median", d->median);
        o += toml_line("log_sd", d->log_sd);
      }
      o += toml_line("mass_exponent", d->mass_exponent);
    }
    for (const auto& x : c.system.species) {
      o += "\n[[species]]\n";
      o += toml_line("diameter", x.diameter);
      o += toml_line("mass", x.mass_value());
      o += toml_line("fraction", x.fraction);
    }
  }

  for (const auto& s : c.stages) {
    o += "\n[[stage]]\n";
    o += toml_line("name", s.name);
    o += toml_line("alpha", s.alpha);
    if (s.shear_rate.energy_balance) {
      o += toml_line("shear_rate", std::string("energy-balance"));
    } else {
      o += toml_line("shear_rate", s.shear_rate.value);
    }
    if (s.collisions) o += toml_line("collisions", cnt(*s.collisions));
    if (s.time) o += toml_line("time", *s.time);
    o += toml_line("tc", s.tc);
    o += toml_line("rule", s.rule.empty() ? std::string(rule_name(stage_rule(s))) : s.rule);
    for (const auto& [k, v] : s.rule_parameters) o += toml_line(k, v);
    if (c.system.rough()) o += toml_line("beta", s.beta);
  }

  const auto& out = c.output;
  o += "\n[output]\n";
  if (out.every_time) {
    o += toml_line("every_time", *out.every_time);
  } else {
    o += toml_line("every_collisions", cnt(out.every_collisions));
  }
  o += toml_line("snapshot_every_collisions", cnt(out.snapshot_every_collisions));
  o += toml_line("trajectory_every_collisions", cnt(out.trajectory_every_collisions));
  o += toml_line("checkpoint_every_collisions", cnt(out.checkpoint_every_collisions));
  o += toml_line("profile_bins", std::int64_t{out.profile_bins});
  o += toml_line("local_flow_bins", std::int64_t{out.local_flow_bins});
  toml::array modes;
  for (const int m : out.modes) modes.push_back(std::int64_t{m});
  o += toml_line("modes", std::move(modes));
  o += toml_line("xyz", out.xyz);
  o += toml_line("h5md", out.h5md);

  o += "\n[engine]\n";
  if (c.engine.rebase_every_collisions) {
    o += toml_line("rebase_every_collisions", cnt(*c.engine.rebase_every_collisions));
  }
  o += toml_line("cell_scheme", c.engine.cell_scheme);
  o += toml_line("neighbour_shells", c.engine.neighbour_shells);
  o += toml_line("shell_skin", c.engine.shell_skin);
  return o;
}

void resolve_initial_state(RunConfig& c, const Snapshot& s) {
  const std::string file =
      c.system.init_file ? "'" + *c.system.init_file + "'" : "the initial state";
  const auto n_file = static_cast<std::int64_t>(s.size());
  if (n_file == 0 || !(s.L > 0)) {
    throw ConfigError("system.init_file", "config: system.init_file " + file +
                                              " holds no usable state (no grains or no box)");
  }
  if (c.system.N && *c.system.N != n_file) {
    throw ConfigError("system.N", "config: system.N = " + std::to_string(*c.system.N) +
                                      " but system.init_file " + file + " holds " +
                                      std::to_string(n_file) +
                                      " grains (remove N or make them agree)");
  }
  const bool disks = c.system.dimension == 2;  // density per area (docs/two-dimensions.md)
  const double density = static_cast<double>(n_file) / (disks ? s.L * s.L : s.L * s.L * s.L);
  auto differ = [](double a, double b) { return std::abs(a - b) > 1e-12 * std::abs(b); };
  if (c.system.box && differ(*c.system.box, s.L)) {
    throw ConfigError("system.box", "config: system.box = " + format_shortest(*c.system.box) +
                                        " but system.init_file " + file + " has L = " +
                                        format_shortest(s.L) + " (remove box or make them agree)");
  }
  if (c.system.density && differ(*c.system.density, density)) {
    throw ConfigError("system.density",
                      "config: system.density = " + format_shortest(*c.system.density) +
                          " but system.init_file " + file + " has density N / L^" +
                          (disks ? "2" : "3") + " = " + format_shortest(density) +
                          " (remove density or make them agree)");
  }
  if (disks && density > 4 * kMaxAreaFraction / std::numbers::pi) {
    throw ConfigError(
        "system.init_file",
        "config: system.init_file " + file + " has density N / L^2 = " + format_shortest(density) +
            ", area fraction " + format_shortest(std::numbers::pi * density / 4) + " > " +
            format_shortest(kMaxAreaFraction) + " (random close packing of disks is 0.82)");
  }
  // A mixture's number density may exceed that of unit spheres (small grains); the run checks
  // its grains for overlaps at their own contact distances.
  if (density > kMaxDensity && !c.system.mixture() && !disks) {
    throw ConfigError("system.init_file", "config: system.init_file " + file + " has density " +
                                              format_shortest(density) +
                                              ", beyond random close packing" +
                                              density_limit_note(density));
  }
  c.system.N = n_file;
  if (!c.system.density && !c.system.box) c.system.box = s.L;
}

std::string join_keys(const std::vector<std::string>& keys) {
  return join(keys);
}

std::string did_you_mean(std::string_view key, const std::vector<std::string>& allowed) {
  return suggestion(key, allowed);
}

}  // namespace granshear::io
