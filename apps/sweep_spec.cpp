#include "sweep_spec.hpp"

#include <toml++/toml.h>

#include <algorithm>

#include "io/atomic_file.hpp"
#include "io/number_format.hpp"
#include "sweep_values.hpp"

namespace granshear::apps::sweep {

SweepSpec read_sweep_file(const fs::path& path) {
  SweepSpec s;
  s.file = fs::absolute(path).lexically_normal();
  try {
    s.text = io::read_file(s.file);
  } catch (const std::exception& e) {
    throw SweepError(std::string("sweep: cannot read the sweep file: ") + e.what());
  }
  toml::table root;
  try {
    root = toml::parse(s.text, path.string());
  } catch (const toml::parse_error& e) {
    throw SweepError("sweep: " + path.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) +
                     ": syntax error: " + std::string(e.description()));
  }
  check_keys(root, "", {"sweep", "grid", "point", "resources", "melt", "production"});

  const toml::table* sw = root["sweep"].as_table();
  if (!sw) {
    fail(
        "the sweep file needs a [sweep] table with base = \"<run configuration>\" (see "
        "docs/cluster.md)");
  }
  check_keys(*sw, "sweep", {"base", "stage", "seed", "set"});
  const toml::node* base = sw->get("base");
  if (!base)
    fail(
        "sweep.base is required: the run configuration the sweep varies (a path relative to the "
        "sweep file)",
        sw);
  auto base_path = base->value_exact<std::string>();
  if (!base_path || base_path->empty())
    fail("sweep.base must be the path of a run configuration, got " + describe(*base), base);
  s.base = fs::path(*base_path);
  if (s.base.is_relative()) s.base = (s.file.parent_path() / s.base).lexically_normal();
  if (!fs::is_regular_file(s.base)) {
    fail("sweep.base = '" + *base_path + "': no such file " + s.base.string(), base);
  }
  if (const toml::node* st = sw->get("stage")) {
    if (auto name = st->value_exact<std::string>()) {
      s.stage_key = *name;
    } else if (auto idx = st->value_exact<std::int64_t>()) {
      if (*idx < 0)
        fail("sweep.stage = " + std::to_string(*idx) +
                 " must be a stage name or a 0-based index >= 0",
             st);
      s.stage_key = std::to_string(*idx);
    } else {
      fail("sweep.stage must be a stage name or 0-based index, got " + describe(*st), st);
    }
  }
  if (const toml::node* sd = sw->get("seed")) {
    const std::int64_t v = integer_value(*sd, "sweep.seed");
    if (v < 0) fail("sweep.seed = " + std::to_string(v) + " must be >= 0", sd);
    s.seed = static_cast<std::uint64_t>(v);
  }
  if (const toml::node* set = sw->get("set")) {
    const toml::array* a = set->as_array();
    if (!a) fail("sweep.set must be an array of \"key=value\" strings, got " + describe(*set), set);
    for (std::size_t k = 0; k < a->size(); ++k) {
      auto v = a->get(k)->value_exact<std::string>();
      if (!v)
        fail("sweep.set[" + std::to_string(k) + "] must be a \"key=value\" string, got " +
                 describe(*a->get(k)),
             a->get(k));
      s.sets.push_back(*v);
    }
  }

  std::vector<std::int64_t> default_replicas{1};
  const toml::table* grid = root["grid"].as_table();
  if (root.get("grid") && !grid) fail("grid must be a table ([grid])", root.get("grid"));
  if (grid) {
    check_keys(*grid, "grid", {"alpha", "N", "density", "seeds"});
    std::vector<std::optional<double>> alphas{std::nullopt}, densities{std::nullopt};
    std::vector<std::optional<std::int64_t>> ns{std::nullopt};
    if (const toml::node* n = grid->get("alpha")) {
      alphas.clear();
      for (const auto& [node, key] : value_list(*n, "grid.alpha")) {
        const double a = alpha_value(*node, key);
        if (std::find(alphas.begin(), alphas.end(), a) != alphas.end())
          fail(key + " = " + io::format_shortest(a) + " repeats an earlier value", node);
        alphas.push_back(a);
      }
    }
    if (const toml::node* n = grid->get("N")) {
      ns.clear();
      for (const auto& [node, key] : value_list(*n, "grid.N")) {
        const std::int64_t v = particles_value(*node, key);
        if (std::find(ns.begin(), ns.end(), v) != ns.end())
          fail(key + " = " + std::to_string(v) + " repeats an earlier value", node);
        ns.push_back(v);
      }
    }
    if (const toml::node* n = grid->get("density")) {
      densities.clear();
      for (const auto& [node, key] : value_list(*n, "grid.density")) {
        const double d = density_value(*node, key);
        if (std::find(densities.begin(), densities.end(), d) != densities.end())
          fail(key + " = " + io::format_shortest(d) + " repeats an earlier value", node);
        densities.push_back(d);
      }
    }
    if (const toml::node* n = grid->get("seeds")) default_replicas = seeds_value(*n, "grid.seeds");
    for (const auto& d : densities) {
      for (std::size_t in = 0; in < ns.size(); ++in) {
        const auto& n = ns[in];
        for (const auto& a : alphas) {
          Point p;
          p.N = n;
          p.N_key = "grid.N";
          if (grid->get("N") && grid->get("N")->is_array()) {
            p.N_key += '[';
            p.N_key += std::to_string(in);
            p.N_key += ']';
          }
          p.density = d;
          p.alpha = a;
          p.replicas = default_replicas;
          p.origin = "grid";
          p.at = where(*grid);
          s.points.push_back(p);
        }
      }
    }
  }
  if (const toml::node* pts = root.get("point")) {
    const toml::array* a = pts->as_array();
    if (!a || !a->is_array_of_tables()) fail("point must be an array of tables ([[point]])", pts);
    for (std::size_t k = 0; k < a->size(); ++k) {
      const toml::table& t = *a->get(k)->as_table();
      const std::string sec = "point[" + std::to_string(k) + "]";
      std::vector<std::string> keys = {"alpha", "N", "density", "seeds"};
      keys.insert(keys.end(), std::begin(kResourceKeys), std::end(kResourceKeys));
      check_keys(t, sec, keys);
      // alpha, N and density: a value or an array of values (every combination).
      std::vector<std::optional<double>> alphas{std::nullopt}, densities{std::nullopt};
      std::vector<std::pair<std::optional<std::int64_t>, std::string>> ns{{std::nullopt, ""}};
      if (const toml::node* n = t.get("alpha")) {
        alphas.clear();
        for (const auto& [node, key] : value_list(*n, sec + ".alpha")) {
          const double v = alpha_value(*node, key);
          if (std::find(alphas.begin(), alphas.end(), v) != alphas.end())
            fail(key + " = " + io::format_shortest(v) + " repeats an earlier value", node);
          alphas.push_back(v);
        }
      }
      if (const toml::node* n = t.get("N")) {
        ns.clear();
        for (const auto& [node, key] : value_list(*n, sec + ".N")) {
          const std::int64_t v = particles_value(*node, key);
          for (const auto& e : ns)
            if (e.first == v)
              fail(key + " = " + std::to_string(v) + " repeats an earlier value", node);
          ns.emplace_back(v, key);
        }
      }
      if (const toml::node* n = t.get("density")) {
        densities.clear();
        for (const auto& [node, key] : value_list(*n, sec + ".density")) {
          const double v = density_value(*node, key);
          if (std::find(densities.begin(), densities.end(), v) != densities.end())
            fail(key + " = " + io::format_shortest(v) + " repeats an earlier value", node);
          densities.push_back(v);
        }
      }
      const std::vector<std::int64_t> replicas =
          t.get("seeds") ? seeds_value(*t.get("seeds"), sec + ".seeds") : default_replicas;
      const ResourceOverride res = resource_keys(t, sec);
      for (const auto& d : densities) {
        for (const auto& [n, nkey] : ns) {
          for (const auto& al : alphas) {
            Point p;
            p.origin = sec;
            p.at = where(t);
            p.alpha = al;
            p.N = n;
            p.N_key = nkey;
            p.density = d;
            p.replicas = replicas;
            p.resources = res;
            s.points.push_back(p);
          }
        }
      }
    }
  }
  if (!grid && !root.get("point")) {
    fail(
        "the sweep file lists no runs: give a [grid] (alpha, N, density, seeds) or [[point]] "
        "tables (see docs/cluster.md)");
  }

  if (const toml::node* m = root.get("melt")) {
    const toml::table* t = m->as_table();
    if (!t) fail("melt must be a table ([melt])", m);
    check_keys(*t, "melt", {"reuse", "collisions_per_particle"});
    if (const toml::node* n = t->get("reuse")) {
      auto b = n->value_exact<bool>();
      if (!b) fail("melt.reuse must be true or false, got " + describe(*n), n);
      s.melt.reuse = *b;
      s.melt.reuse_at = where(*n);
    }
    if (const toml::node* n = t->get("collisions_per_particle")) {
      const double c = number_value(*n, "melt.collisions_per_particle");
      if (!(c > 0 && c <= 1e9))
        fail("melt.collisions_per_particle = " + io::format_shortest(c) +
                 " is out of range: must be in (0, 1e9]",
             n);
      s.melt.collisions_per_particle = c;
    }
  }
  if (const toml::node* pr = root.get("production")) {
    const toml::table* t = pr->as_table();
    if (!t) fail("production must be a table ([production])", pr);
    check_keys(*t, "production",
               {"growth_times", "liftup_times", "min_time", "max_time", "samples_per_time",
                "min_samples", "max_samples"});
    ProductionSpec& ps = s.production;
    ps.set = true;
    auto positive = [&](const char* key, double& out, bool zero_ok) {
      const toml::node* n = t->get(key);
      if (!n) return;
      const std::string k = std::string("production.") + key;
      const double v = number_value(*n, k);
      if (!(zero_ok ? v >= 0 : v > 0) || v > 1e12)
        fail(k + " = " + io::format_shortest(v) + " is out of range: must be " +
                 (zero_ok ? ">= 0" : "> 0") + " (and at most 1e12)",
             n);
      out = v;
    };
    positive("growth_times", ps.growth_times, true);
    positive("liftup_times", ps.liftup_times, true);
    positive("min_time", ps.min_time, true);
    positive("max_time", ps.max_time, false);
    positive("samples_per_time", ps.samples_per_time, false);
    if (const toml::node* n = t->get("min_samples")) {
      ps.min_samples = integer_value(*n, "production.min_samples");
      if (ps.min_samples < 1 || ps.min_samples > 100000000)
        fail("production.min_samples = " + std::to_string(ps.min_samples) +
                 " is out of range: must be in 1 .. 1e8",
             n);
    }
    if (const toml::node* n = t->get("max_samples")) {
      ps.max_samples = integer_value(*n, "production.max_samples");
      if (ps.max_samples < 1 || ps.max_samples > 100000000)
        fail("production.max_samples = " + std::to_string(ps.max_samples) +
                 " is out of range: must be in 1 .. 1e8",
             n);
    }
    if (ps.min_samples > ps.max_samples)
      fail("production.min_samples = " + std::to_string(ps.min_samples) +
               " exceeds production.max_samples = " + std::to_string(ps.max_samples),
           pr);
    if (ps.growth_times == 0 && ps.liftup_times == 0 && ps.min_time == 0)
      fail("[production] gives no length: set growth_times, liftup_times or min_time > 0", pr);
    if (ps.min_time > ps.max_time)
      fail("production.min_time = " + io::format_shortest(ps.min_time) +
               " exceeds production.max_time = " + io::format_shortest(ps.max_time),
           pr);
  }

  if (const toml::node* r = root.get("resources")) {
    const toml::table* t = r->as_table();
    if (!t) fail("resources must be a table ([resources])", r);
    std::vector<std::string> keys(std::begin(kResourceKeys), std::end(kResourceKeys));
    keys.push_back("when");
    check_keys(*t, "resources", keys);
    resource_keys(*t, "resources").apply(s.resources);
    if (const toml::node* w = t->get("when")) {
      const toml::array* a = w->as_array();
      if (!a || !a->is_array_of_tables())
        fail("resources.when must be an array of tables ([[resources.when]])", w);
      for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table& wt = *a->get(k)->as_table();
        const std::string sec = "resources.when[" + std::to_string(k) + "]";
        std::vector<std::string> when_keys = {"N", "alpha", "density"};
        when_keys.insert(when_keys.end(), std::begin(kResourceKeys), std::end(kResourceKeys));
        check_keys(wt, sec, when_keys);
        ResourceRule rule;
        if (const toml::node* n = wt.get("N")) {
          for (const auto& [node, key] : value_list(*n, sec + ".N"))
            rule.N.push_back(particles_value(*node, key));
        }
        if (const toml::node* n = wt.get("alpha")) {
          for (const auto& [node, key] : value_list(*n, sec + ".alpha"))
            rule.alpha.push_back(alpha_value(*node, key));
        }
        if (const toml::node* n = wt.get("density")) {
          for (const auto& [node, key] : value_list(*n, sec + ".density"))
            rule.density.push_back(density_value(*node, key));
        }
        rule.resources = resource_keys(wt, sec);
        if (rule.resources.empty()) {
          fail(sec + " sets no resource: give cores, memory, time, partition or account", &wt);
        }
        s.rules.push_back(rule);
      }
    }
  }
  return s;
}
}  // namespace granshear::apps::sweep
