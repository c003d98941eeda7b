// granshear._core: the compiled half of the Python interface (docs/python.md). A thin layer over
// simulation::Simulation (the driver of `granshear run`) and the theory library; the Python
// package (python/granshear/simulation.py, theory.py) gives it its public shape.
//
// Errors: bad input (configuration, set-up, resume) raises ValueError with the message
// `granshear run` prints before its exit 2; failures while running raise RuntimeError; a signal
// (SIGINT/SIGTERM) while running ends run_until at an event boundary with "interrupted".
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/hard_sphere_phases.hpp"
#include "io/config.hpp"
#include "io/error.hpp"
#include "simulation/simulation.hpp"
#include "theory/enskog.hpp"
#include "theory/linear_operator.hpp"
#include "theory/mode_correlation.hpp"
#include "theory/propagator.hpp"
#include "theory/report.hpp"
#include "theory/spectrum.hpp"
#include "theory/stability.hpp"
#include "theory/uniform_shear.hpp"

namespace py = pybind11;
namespace gs = granshear;
namespace sim = granshear::simulation;

namespace {

// Set-up problems are bad input (the CLI's exit 2): ValueError with the CLI's message. The CLI
// prefixes SetupError and io::Error with "granshear run: "; ConfigError messages stand alone.
template <class F>
auto as_value_error(F&& f) {
  try {
    return f();
  } catch (const gs::io::ConfigError& e) {
    throw py::value_error(e.what());
  } catch (const sim::SetupError& e) {
    throw py::value_error(std::string("granshear run: ") + e.what());
  } catch (const gs::io::Error& e) {
    throw py::value_error(std::string("granshear run: ") + e.what());
  }
}

py::array_t<double> vec3_array(const std::vector<gs::Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    m(i, 0) = v[i].x;
    m(i, 1) = v[i].y;
    m(i, 2) = v[i].z;
  }
  return a;
}

py::array_t<double> doubles(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(double));
  return a;
}

py::dict profile_dict(const gs::observables::Profile& p) {
  py::dict d;
  d["axis"] = p.axis == 1 ? "y" : "z";
  d["center"] = doubles(p.center);
  d["count"] = doubles(p.count);
  d["density"] = doubles(p.density);
  d["ux_lab"] = doubles(p.ux_lab);
  d["ux"] = doubles(p.ux);
  d["uy"] = doubles(p.uy);
  d["uz"] = doubles(p.uz);
  d["T"] = doubles(p.T);
  return d;
}

py::dict snapshot_dict(const gs::Snapshot& s) {
  py::dict d;
  d["L"] = s.L;
  d["shear_rate"] = s.shear_rate;
  d["offset"] = s.offset;
  d["time"] = s.time;
  d["collisions"] = s.collisions;
  d["positions"] = vec3_array(s.r);
  d["velocities"] = vec3_array(s.v);
  py::array_t<std::int32_t> img({static_cast<py::ssize_t>(s.size()), py::ssize_t{3}});
  auto m = img.mutable_unchecked<2>();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int k = 0; k < 3; ++k) m(i, k) = s.image[i][k];
  }
  d["image"] = img;
  if (!s.omega.empty()) {  // rough spheres
    d["angular_velocities"] = vec3_array(s.omega);
    d["inertia"] = s.inertia;
  }
  if (!s.diameter.empty()) {  // mixtures (docs/mixtures.md)
    d["diameters"] = doubles(s.diameter);
    d["masses"] = doubles(s.mass);
    py::array_t<std::int32_t> sp(static_cast<py::ssize_t>(s.size()));
    auto w = sp.mutable_unchecked<1>();
    for (std::size_t i = 0; i < s.size(); ++i) w(i) = s.species.empty() ? -1 : s.species[i];
    d["species"] = sp;
  }
  return d;
}

struct Core {
  std::optional<sim::Simulation> s;
  sim::Simulation& get() {
    if (!s) throw std::logic_error("granshear: the simulation is closed");
    return *s;
  }
};

sim::RunOptions options(const std::filesystem::path& out, bool quiet, const std::string& cmd) {
  sim::RunOptions o;
  o.out_dir = out;
  o.quiet = quiet;
  o.command_line = cmd;
  return o;
}

py::object json_loads(const std::string& s) {
  return py::module_::import("json").attr("loads")(s);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "granshear's compiled core (use the granshear package, docs/python.md)";

  // --- configuration ------------------------------------------------------------------------
  m.def(
      "load_config",
      [](const std::filesystem::path& path, const std::vector<std::string>& overrides) {
        return as_value_error(
            [&] { return gs::io::to_toml(gs::io::load_config(path, overrides)); });
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
      "Validate a TOML file exactly as `granshear run` does; the effective configuration as TOML.");
  m.def(
      "parse_config",
      [](const std::string& text, const std::string& source, const std::filesystem::path& base) {
        return as_value_error(
            [&] { return gs::io::to_toml(gs::io::parse_config(text, {}, source, base)); });
      },
      py::arg("text"), py::arg("source") = "", py::arg("base_dir") = std::filesystem::path{});

  // --- the simulation -----------------------------------------------------------------------
  py::class_<Core>(m, "Simulation")
      .def_static(
          "create_from_file",
          [](const std::filesystem::path& path, const std::vector<std::string>& overrides,
             const std::filesystem::path& out, bool quiet, const std::string& cmd) {
            return as_value_error([&] {
              Core c;
              c.s.emplace(sim::Simulation::create(gs::io::load_config(path, overrides),
                                                  options(out, quiet, cmd)));
              return c;
            });
          },
          py::arg("path"), py::arg("overrides"), py::arg("out"), py::arg("quiet"),
          py::arg("command_line") = "")
      .def_static(
          "create_from_text",
          [](const std::string& text, const std::string& source, const std::filesystem::path& base,
             const std::filesystem::path& out, bool quiet, const std::string& cmd) {
            return as_value_error([&] {
              Core c;
              c.s.emplace(sim::Simulation::create(gs::io::parse_config(text, {}, source, base),
                                                  options(out, quiet, cmd)));
              return c;
            });
          },
          py::arg("text"), py::arg("source"), py::arg("base_dir"), py::arg("out"), py::arg("quiet"),
          py::arg("command_line") = "")
      .def_static(
          "resume",
          [](const std::filesystem::path& dir, bool quiet) {
            return as_value_error([&] {
              Core c;
              c.s.emplace(sim::Simulation::resume(options(dir, quiet, "")));
              return c;
            });
          },
          py::arg("dir"), py::arg("quiet"))
      .def(
          "run_until",
          [](Core& c, std::optional<std::uint64_t> collisions, std::optional<double> time,
             bool stage_end) {
            sim::Simulation::Limits lim;
            if (collisions) lim.collisions = *collisions;
            if (time) {
              lim.has_time = true;
              lim.time = *time;
            }
            lim.stage_end = stage_end;
            sim::Simulation& s = c.get();
            sim::Simulation::Pause p;
            {
              py::gil_scoped_release release;
              p = s.run_until(lim);
            }
            switch (p) {
              case sim::Simulation::Pause::kFinished:
                return std::string("finished");
              case sim::Simulation::Pause::kLimit:
                return std::string("limit");
              case sim::Simulation::Pause::kStageEnd:
                return std::string("stage_end");
              default:
                return std::string("interrupted");
            }
          },
          py::arg("collisions") = py::none(), py::arg("time") = py::none(),
          py::arg("stage_end") = false,
          "Run the schedule (GIL released) until the limits; 'finished', 'limit', 'stage_end' or "
          "'interrupted' (SIGINT/SIGTERM: the checkpoint is written).")
      .def("interrupted_signal", [](Core& c) { return c.get().interrupted_signal(); })
      .def("status",
           [](Core& c) {
             const sim::Simulation::Status st = c.get().status();
             py::dict d;
             d["collisions"] = st.collisions;
             d["events"] = st.events;
             d["time"] = st.time;
             d["stage"] = st.stage;
             d["stages"] = st.stages;
             d["stage_name"] = st.stage_name;
             d["alpha"] = st.alpha;
             d["tc"] = st.tc;
             d["shear_rate"] = st.shear_rate;
             d["box"] = st.box;
             d["particles"] = st.particles;
             d["finished"] = st.finished;
             return d;
           })
      .def("snapshot", [](Core& c) { return snapshot_dict(c.get().snapshot()); })
      .def(
          "observe",
          [](Core& c, bool restart_window) {
            const sim::Simulation::Observation o = c.get().observe(restart_window);
            py::dict values;
            for (std::size_t k = 0; k < o.names.size(); ++k)
              values[py::str(o.names[k])] = o.values[k];
            py::list modes;
            for (const auto& set : o.modes) {
              py::dict md;
              md["m"] = set.m;
              md["k"] = set.k;
              md["Tbar"] = set.Tbar;
              for (int f = 0; f < gs::observables::kNumModeFields; ++f) {
                const auto& a = set.field[f];
                md[gs::observables::mode_field_name(static_cast<gs::observables::ModeField>(f))] =
                    py::make_tuple(a.value, a.floor);
              }
              modes.append(md);
            }
            py::dict d;
            d["values"] = values;
            d["profile_y"] = profile_dict(o.profile_y);
            d["profile_z"] = profile_dict(o.profile_z);
            d["modes"] = modes;
            auto sym = [](const gs::Sym3& t) {
              py::array_t<double> a({py::ssize_t{3}, py::ssize_t{3}});
              auto m = a.mutable_unchecked<2>();
              m(0, 0) = t.xx;
              m(1, 1) = t.yy;
              m(2, 2) = t.zz;
              m(0, 1) = m(1, 0) = t.xy;
              m(0, 2) = m(2, 0) = t.xz;
              m(1, 2) = m(2, 1) = t.yz;
              return a;
            };
            py::dict w;
            w["duration"] = o.window.time;
            w["collisions"] = o.window.collisions;
            w["energy_loss"] = o.window.energy_loss;
            w["kinetic"] = sym(o.window.kinetic);
            w["virial"] = sym(o.window.virial);
            d["window"] = w;
            return d;
          },
          py::arg("restart_window") = true)
      .def(
          "change",
          [](Core& c, std::optional<double> alpha, std::optional<double> tc,
             std::optional<double> shear_rate, bool energy_balance) {
            std::optional<gs::io::ShearRate> a;
            if (energy_balance) {
              a = gs::io::ShearRate::balance();
            } else if (shear_rate) {
              a = gs::io::ShearRate::fixed(*shear_rate);
            }
            try {
              c.get().change(alpha, tc, a);
            } catch (const gs::io::ConfigError& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("alpha") = py::none(), py::arg("tc") = py::none(),
          py::arg("shear_rate") = py::none(), py::arg("energy_balance") = false)
      .def("write_checkpoint", [](Core& c) { c.get().write_checkpoint(); })
      .def("config_toml", [](Core& c) { return gs::io::to_toml(c.get().config()); })
      .def("out_dir", [](Core& c) { return c.get().out_dir(); })
      .def("close", [](Core& c) { c.s.reset(); });

  // --- theory (the numbers of `granshear theory --json`) -------------------------------------
  namespace th = granshear::theory;
  m.def(
      "theory_json",
      [](double n, double alpha, double particles, double T, int dimension) {
        const th::StabilitySummary s = th::stability_summary(n, alpha, particles, T, dimension);
        const th::LinearizedHydrodynamics op =
            th::LinearizedHydrodynamics::steady(n, T, alpha, dimension);
        return json_loads(th::theory_command_json(s, op).dump());
      },
      py::arg("density"), py::arg("alpha"), py::arg("particles"), py::arg("temperature"),
      py::arg("dimension") = 3);
  m.def(
      "coefficients",
      [](double n, double alpha, double T) {
        const th::LinearizedHydrodynamics op(n, T, alpha);
        return json_loads(th::to_json(op.coefficients().value).dump());
      },
      py::arg("density"), py::arg("alpha"), py::arg("temperature"));
  m.def("energy_balance_shear_rate", &th::energy_balance_shear_rate, py::arg("density"),
        py::arg("temperature"), py::arg("alpha"), py::arg("dimension") = 3);
  m.def(
      "spectrum",
      [](double n, double alpha, double T, double k, std::optional<double> a) {
        const th::LinearizedHydrodynamics op = a ? th::LinearizedHydrodynamics(n, T, alpha, *a)
                                                 : th::LinearizedHydrodynamics(n, T, alpha);
        return json_loads(th::eigenvalues_json(th::spectrum(op, k)).dump());
      },
      py::arg("density"), py::arg("alpha"), py::arg("temperature"), py::arg("k"),
      py::arg("shear_rate") = py::none());
  // The left and right eigenvectors of the longitudinal (n, T, u_z) branches at k along z, in the
  // simulation's mode variables (A_n, A_T, A_uz; docs/observables.md section 3): p = left . A
  // follows exp(rate t) in the linear regime. What a growth fit of one branch projects on.
  m.def(
      "longitudinal_projectors",
      [](double n, double alpha, double T, double k, std::optional<double> a) {
        const th::LinearizedHydrodynamics op = a ? th::LinearizedHydrodynamics(n, T, alpha, *a)
                                                 : th::LinearizedHydrodynamics(n, T, alpha);
        py::list out;
        for (const th::LongitudinalProjector& p : th::longitudinal_projectors(op, k)) {
          py::dict d;
          d["branch"] = std::string(th::branch_name(p.branch));
          d["rate"] = p.rate;
          d["left"] = std::vector<th::Complex>(p.left.data(), p.left.data() + 3);
          d["right"] = std::vector<th::Complex>(p.right.data(), p.right.data() + 3);
          d["condition"] = p.condition;
          d["valid"] = p.valid;
          out.append(d);
        }
        return out;
      },
      py::arg("density"), py::arg("alpha"), py::arg("temperature"), py::arg("k"),
      py::arg("shear_rate") = py::none());
  m.def(
      "transient_gain",
      [](double n, double alpha, double T, double k) {
        const th::LinearizedHydrodynamics op(n, T, alpha);
        return json_loads(th::to_json(th::transient_gain(op, k)).dump());
      },
      py::arg("density"), py::arg("alpha"), py::arg("temperature"), py::arg("k"));
  m.def(
      "critical_wavevector",
      [](double n, double alpha, double T) {
        const th::LinearizedHydrodynamics op(n, T, alpha);
        return th::critical_wavevector_closed_form(op);
      },
      py::arg("density"), py::arg("alpha"), py::arg("temperature"));
  m.def("critical_particle_number", &th::critical_particle_number, py::arg("density"),
        py::arg("k_c"), py::arg("dimension") = 3);
  m.def("critical_alpha", &th::critical_alpha, py::arg("density"), py::arg("particles"),
        py::arg("alpha_min") = 0.005, py::arg("dimension") = 3, py::arg("theta") = 0.0);
  // The density range every command accepts (core/hard_sphere_phases.hpp).
  m.def("max_density", [] { return granshear::kMaxDensity; });
}
