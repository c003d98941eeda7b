#include "sweep_plan.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <numbers>

#include "io/number_format.hpp"
#include "sweep_seeds.hpp"
#include "sweep_values.hpp"
#include "theory/linear_operator.hpp"
#include "theory/stability.hpp"

namespace granshear::apps::sweep {

namespace {

// Collisions per unit time of N grains at density n and temperature T (Enskog, sigma = 1):
// spheres (d = 3, Carnahan-Starling contact value) N / 2 * 4 sqrt(pi) n chi sqrt(T); disks
// (d = 2, Henderson's contact value chi = (1 - 7 phi / 16) / (1 - phi)^2, phi = pi n / 4)
// N / 2 * 2 sqrt(pi) n chi sqrt(T).
double collision_rate(double N, double density, double T, int dimension) {
  if (dimension == 2) {
    const double phi = std::numbers::pi * density / 4.0;
    const double chi = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    return 0.5 * N * 2.0 * std::sqrt(std::numbers::pi) * density * chi * std::sqrt(T);
  }
  const double phi = std::numbers::pi * density / 6.0;
  const double chi = (1.0 - phi / 2.0) / std::pow(1.0 - phi, 3);
  return 0.5 * N * 4.0 * std::sqrt(std::numbers::pi) * density * chi * std::sqrt(T);
}

bool is_fcc_number(std::int64_t N) {
  if (N <= 0 || N % 4 != 0) return false;
  const auto m = static_cast<std::int64_t>(std::llround(std::cbrt(static_cast<double>(N / 4))));
  for (std::int64_t k = std::max<std::int64_t>(1, m - 1); k <= m + 1; ++k)
    if (4 * k * k * k == N) return true;
  return false;
}

std::string fcc_neighbours(std::int64_t N) {
  std::int64_t m = 1;
  while (4 * (m + 1) * (m + 1) * (m + 1) <= N) ++m;
  std::string s = "nearest valid values: ";
  if (4 * m * m * m < N)
    s += std::to_string(4 * m * m * m) + " (M = " + std::to_string(m) + ") and ";
  return s + std::to_string(4 * (m + 1) * (m + 1) * (m + 1)) + " (M = " + std::to_string(m + 1) +
         ")";
}

toml::table* stage_table(toml::table& root, std::size_t index) {
  toml::array* a = root["stage"].as_array();
  return a && index < a->size() ? a->get(index)->as_table() : nullptr;
}

}  // namespace

Plan make_plan(const SweepSpec& spec, const fs::path& sweep_dir) {
  Plan plan;
  plan.spec = spec;
  toml::table base_root;
  try {
    base_root = toml::parse_file(spec.base.string());
  } catch (const toml::parse_error& e) {
    throw SweepError("sweep: base configuration " + spec.base.string() + ":" +
                     std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) +
                     ": syntax error: " + std::string(e.description()));
  }
  for (std::size_t k = 0; k < spec.sets.size(); ++k) {
    try {
      io::apply_override(base_root, spec.sets[k]);
    } catch (const io::ConfigError& e) {
      throw SweepError("sweep: sweep.set[" + std::to_string(k) + "]: " + e.what());
    }
  }
  const fs::path base_dir = spec.base.parent_path();
  io::RunConfig base;
  try {
    base = io::config_from_table(base_root, spec.base.string(), base_dir);
  } catch (const io::ConfigError& e) {
    throw SweepError(
        std::string("sweep: the base configuration (with sweep.set applied) is not valid: ") +
        e.what());
  }
  // The stage alpha applies to.
  if (spec.stage_key) {
    if (auto i = base.find_stage(*spec.stage_key)) {
      plan.stage_index = *i;
    } else if (auto idx = io::parse_int<std::size_t>(*spec.stage_key);
               idx && *idx < base.stages.size()) {
      plan.stage_index = *idx;
    } else {
      std::vector<std::string> names;
      for (const auto& st : base.stages) names.push_back("'" + st.name + "'");
      fail("sweep.stage = '" + *spec.stage_key + "' is not a stage of " + spec.base.string() +
           "; its stages are " + io::join_keys(names) + " (or 0-based indices 0 .. " +
           std::to_string(base.stages.size() - 1) + ")");
    }
  } else {
    plan.stage_index = base.stages.size() - 1;
  }
  plan.stage_name = base.stages[plan.stage_index].name;
  plan.base_seed = spec.seed ? *spec.seed : base.system.seed;

  plan.dimension = base.system.dimension;
  if (spec.melt.reuse && plan.stage_index == 0) {
    fail("[melt] reuse = true needs a melt: the stages before sweep.stage ('" + plan.stage_name +
         "' is the first stage of " + spec.base.string() + ")");
  }
  if (spec.melt.collisions_per_particle && plan.stage_index != 1) {
    fail("melt.collisions_per_particle needs exactly one stage before sweep.stage (the melt); " +
         spec.base.string() + " has " + std::to_string(plan.stage_index));
  }
  for (std::size_t k = 0; spec.melt.reuse && k < plan.stage_index; ++k) {
    if (base.stages[k].alpha != 1.0 || base.stages[k].shear_rate.energy_balance ||
        base.stages[k].shear_rate.value != 0) {
      fail("[melt] reuse = true: stage '" + base.stages[k].name +
           "' before sweep.stage is not an "
           "elastic, unsheared melt (alpha = 1, shear_rate = 0); a shared melt must not depend "
           "on what the sweep varies");
    }
  }
  const double melt_T = base.system.temperature;
  std::map<std::string, std::size_t> melt_index;  // melt id -> plan.melts index

  std::map<std::string, std::string> seen;  // id -> origin
  std::map<std::uint64_t, std::string> seeds;
  for (const Point& p : spec.points) {
    if (!p.N && !base.system.N) {
      fail(p.origin +
           ": N is not known (the base configuration takes N from system.init_file); give N in "
           "the sweep file" +
           p.at);
    }
    const std::int64_t N = p.N ? *p.N : *base.system.N;
    double density = 0;
    if (p.density) {
      density = *p.density;
    } else if (base.system.density) {
      density = *base.system.density;
    } else if (base.system.box) {
      density = static_cast<double>(N) / std::pow(*base.system.box, plan.dimension);
    } else {
      fail(p.origin +
           ": the density is not known (the base configuration takes the box from "
           "system.init_file); give density in the sweep file" +
           p.at);
    }
    const double alpha = p.alpha ? *p.alpha : base.stages[plan.stage_index].alpha;
    if (!base.system.init_file && base.system.lattice == "fcc" && !is_fcc_number(N)) {
      fail((p.N_key.empty() ? std::string("the base configuration's system.N") : p.N_key) + " = " +
           std::to_string(N) + ": system.N = " + std::to_string(N) +
           " is not valid for lattice 'fcc': an fcc lattice holds N = 4 M^3 grains; " +
           fcc_neighbours(N) + p.at);
    }
    for (std::int64_t r : p.replicas) {
      Run run;
      run.id = run_id(N, density, alpha, r);
      run.N = N;
      run.density = density;
      run.alpha = alpha;
      run.replica = r;
      run.seed = spec.melt.reuse ? derive_melt_seed(plan.base_seed, N, density, r)
                                 : derive_seed(plan.base_seed, N, density, alpha, r);
      if (auto it = seen.find(run.id); it != seen.end()) {
        fail(p.origin + " (N = " + std::to_string(N) + ", density = " +
             io::format_shortest(density) + ", alpha = " + io::format_shortest(alpha) +
             ", replica " + std::to_string(r) + ") repeats a run of " + it->second + p.at);
      }
      seen[run.id] = p.origin;
      const std::string seed_owner = spec.melt.reuse ? melt_id(N, density, r) : run.id;
      if (auto it = seeds.find(run.seed); it != seeds.end() && it->second != seed_owner) {
        fail("runs " + it->second + " and " + seed_owner + " derive the same seed " +
             std::to_string(run.seed) + "; change sweep.seed");
      }
      seeds[run.seed] = seed_owner;
      run.resources = spec.resources;
      for (const ResourceRule& rule : spec.rules) {
        if (rule.matches(N, density, alpha)) rule.resources.apply(run.resources);
      }
      p.resources.apply(run.resources);

      // The effective configuration: base + sweep.set + this run's values.
      toml::table root = base_root;
      if (!root.get("system")) root.insert("system", toml::table{});
      toml::table* sys = root["system"].as_table();
      if (!sys) fail("the base configuration's system is not a table");
      if (p.N) sys->insert_or_assign("N", N);
      if (p.density) {
        sys->insert_or_assign("density", density);
        sys->erase("box");
        sys->erase("area_fraction");  // 2-D: the sweep's density is n sigma^2
      }
      sys->insert_or_assign("seed", static_cast<std::int64_t>(run.seed));
      if (p.alpha) stage_table(root, plan.stage_index)->insert_or_assign("alpha", alpha);
      if (spec.melt.collisions_per_particle) {
        stage_table(root, 0)->insert_or_assign(
            "collisions", static_cast<std::int64_t>(std::ceil(*spec.melt.collisions_per_particle *
                                                              static_cast<double>(N))));
        stage_table(root, 0)->erase("time");
      }
      if (spec.production.set) {
        // The theory at the melt's temperature (an elastic melt keeps it exactly).
        const ProductionSpec& ps = spec.production;
        try {
          // d = 3: k along z; d = 2: k along y (the only stationary direction of disks).
          const theory::StabilitySummary ss = theory::stability_summary(
              density, alpha, static_cast<double>(N), melt_T, plan.dimension);
          const theory::LinearizedHydrodynamics op =
              theory::LinearizedHydrodynamics::steady(density, melt_T, alpha, plan.dimension);
          run.growth_rate = ss.growth_rate;
          run.k1 = ss.k_box;
          run.N_c = ss.N_c;
          run.nu = op.kinematic_viscosity();
        } catch (const std::exception& e) {
          fail(p.origin + ": no theory at N = " + std::to_string(N) + ", density = " +
               io::format_shortest(density) + ", alpha = " + io::format_shortest(alpha) +
               " for the [production] lengths: " + e.what() + p.at);
        }
        run.growth_time = 1.0 / std::fabs(run.growth_rate);
        run.liftup_time = 1.0 / (run.nu * run.k1 * run.k1);
        run.production_time = std::clamp(std::max({ps.growth_times * run.growth_time,
                                                   ps.liftup_times * run.liftup_time, ps.min_time}),
                                         ps.min_time, ps.max_time);
        run.every_time = std::min(run.growth_time, run.liftup_time) / ps.samples_per_time;
        run.every_time =
            std::min(run.every_time, run.production_time / static_cast<double>(ps.min_samples));
        run.every_time =
            std::max(run.every_time, run.production_time / static_cast<double>(ps.max_samples));
        run.est_collisions =
            collision_rate(static_cast<double>(N), density, melt_T, plan.dimension) *
            run.production_time;
        toml::table* st = stage_table(root, plan.stage_index);
        st->erase("collisions");
        st->insert_or_assign("time", run.production_time);
        if (!root.get("output")) root.insert("output", toml::table{});
        toml::table* out = root["output"].as_table();
        if (!out) fail("the base configuration's output is not a table");
        out->erase("every_collisions");
        out->insert_or_assign("every_time", run.every_time);
      }
      if (spec.melt.reuse) {
        const std::string mid = melt_id(N, density, r);
        auto it = melt_index.find(mid);
        if (it == melt_index.end()) {
          // The melt: the stages before sweep.stage; the output samples by collisions (its
          // final snapshot is what matters).
          Melt m;
          m.id = mid;
          m.N = N;
          m.density = density;
          m.replica = r;
          m.seed = run.seed;
          m.resources = spec.resources;
          for (const ResourceRule& rule : spec.rules) {
            if (rule.matches(N, density, NAN)) rule.resources.apply(m.resources);
          }
          toml::table mroot = root;
          toml::array stages;
          for (std::size_t k = 0; k < plan.stage_index; ++k)
            stages.push_back(*stage_table(root, k));
          mroot.insert_or_assign("stage", std::move(stages));
          toml::table* mout = mroot["output"].as_table();
          if (!mout) {
            mroot.insert("output", toml::table{});
            mout = mroot["output"].as_table();
          }
          mout->insert_or_assign("xyz", true);
          if (mout->get("every_time")) {
            mout->erase("every_time");
            const double melt_collisions =
                spec.melt.collisions_per_particle
                    ? *spec.melt.collisions_per_particle * static_cast<double>(N)
                    : 1e6;
            mout->insert_or_assign(
                "every_collisions",
                std::max<std::int64_t>(1, static_cast<std::int64_t>(melt_collisions / 100)));
          }
          try {
            m.config = io::config_from_table(mroot, spec.base.string(), base_dir);
          } catch (const io::ConfigError& e) {
            std::string msg = e.what();
            if (msg.rfind("config: ", 0) == 0) msg = msg.substr(8);
            throw SweepError("sweep: melt " + mid + " (" + p.origin + "): " + msg);
          }
          // Its final snapshot is snapshots/snapshot_<collisions, 12 digits>.xyz: the melt
          // stages must be given in collisions, so that the count is known now.
          std::uint64_t mc = 0;
          for (const auto& st : m.config.stages) {
            if (!st.collisions)
              fail("[melt] reuse = true: the melt stage '" + st.name +
                   "' must be given in collisions (not time), so that the name of its final "
                   "snapshot is known before it runs");
            mc += *st.collisions;
          }
          m.est_collisions = static_cast<double>(mc);
          char name[64];
          std::snprintf(name, sizeof name, "snapshot_%012llu.xyz",
                        static_cast<unsigned long long>(mc));
          m.final_snapshot = (sweep_dir / "melts" / mid / "snapshots" / name).string();
          it = melt_index.emplace(mid, plan.melts.size()).first;
          plan.melts.push_back(std::move(m));
        }
        const Melt& m = plan.melts[it->second];
        run.melt = mid;
        // The production: the stages from sweep.stage on, starting from the melt's final state.
        toml::array stages;
        const toml::array* all = root["stage"].as_array();
        for (std::size_t k = plan.stage_index; k < all->size(); ++k) stages.push_back(*all->get(k));
        root.insert_or_assign("stage", std::move(stages));
        sys->insert_or_assign("init_file", m.final_snapshot);
        sys->insert_or_assign("N", N);
        sys->insert_or_assign("density", density);
        sys->erase("box");
      }
      try {
        run.config = io::config_from_table(root, spec.base.string(), base_dir);
      } catch (const io::ConfigError& e) {
        std::string msg = e.what();
        if (msg.rfind("config: ", 0) == 0) msg = msg.substr(8);
        throw SweepError("sweep: run " + run.id + " (" + p.origin + "): " + msg);
      }
      plan.runs.push_back(std::move(run));
    }
  }
  return plan;
}
}  // namespace granshear::apps::sweep
