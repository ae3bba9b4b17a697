// The compiled half of `import granseg` (python/granseg/__init__.py is the other): configs
// with the CLI's validation, runs in-process, and a System stepped by hand. Everything goes
// through the same library code as the command line, so a run here is the CLI's run.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <csignal>
#include <functional>
#include <memory>
#include <sstream>

#include "config/config.hpp"
#include "core/build_info.hpp"
#include "flux/flux_model.hpp"
#include "flux/flux_table.hpp"
#include "measure/containment_guard.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"
#include "scenario/scenario.hpp"

namespace py = pybind11;
using namespace granseg;

namespace {

// TOML <-> Python, for the plain values a config holds.
py::object to_python(const toml::node& n) {
  if (auto* t = n.as_table()) {
    py::dict d;
    for (const auto& [k, v] : *t) d[py::str(std::string(k.str()))] = to_python(v);
    return d;
  }
  if (auto* a = n.as_array()) {
    py::list l;
    for (const auto& v : *a) l.append(to_python(v));
    return l;
  }
  if (auto v = n.value_exact<std::string>()) return py::str(*v);
  if (auto v = n.value_exact<bool>()) return py::bool_(*v);
  if (auto v = n.value_exact<std::int64_t>()) return py::int_(*v);
  if (auto v = n.value_exact<double>()) return py::float_(*v);
  throw py::type_error("granseg: a TOML value of a kind a config never holds");
}

toml::table dict_to_table(const py::dict& d, const std::string& where);

// A Python value as the TOML node the CLI's parser would make of it (`where`: its key, for
// the error).
std::unique_ptr<toml::node> toml_node_of(const py::handle& v, const std::string& where) {
  if (py::isinstance<py::bool_>(v)) return std::make_unique<toml::value<bool>>(v.cast<bool>());
  if (py::isinstance<py::int_>(v)) return std::make_unique<toml::value<std::int64_t>>(v.cast<std::int64_t>());
  if (py::isinstance<py::float_>(v)) return std::make_unique<toml::value<double>>(v.cast<double>());
  if (py::isinstance<py::str>(v)) return std::make_unique<toml::value<std::string>>(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) return std::make_unique<toml::table>(dict_to_table(v.cast<py::dict>(), where + "."));
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    auto a = std::make_unique<toml::array>();
    for (const auto& e : v) a->push_back(std::move(*toml_node_of(e, where + "[]")));
    return a;
  }
  throw ConfigError(where, std::string("a value of Python type ") +
                               py::str(v.get_type().attr("__name__")).cast<std::string>() +
                               " (expected a number, string, boolean, list or dict)");
}

toml::table dict_to_table(const py::dict& d, const std::string& where) {
  toml::table t;
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k).cast<std::string>();
    t.insert_or_assign(key, std::move(*toml_node_of(v, where + key)));
  }
  return t;
}

// The user's config: a TOML table with dotted-key overrides, validated on every change
// exactly as the CLI validates a file with --set.
class ConfigHandle {
 public:
  explicit ConfigHandle(toml::table t) : table_(std::move(t)) { config(); }
  static ConfigHandle from_file(const std::filesystem::path& path) {
    try {
      return ConfigHandle(toml::parse_file(path.string()));
    } catch (const toml::parse_error& e) {
      std::ostringstream s;
      s << e;
      throw ConfigError("", path.string() + ": " + s.str());
    }
  }
  static ConfigHandle from_dict(const py::dict& d) { return ConfigHandle(dict_to_table(d, "")); }

  Config config() const { return config_from_toml(table_); }
  Config resolved_config() const { return resolve_config(config()); }

  void set(const std::string& key, const py::handle& value) {
    toml::table t = table_;
    set_at_path(t, key, std::move(*toml_node_of(value, key)));
    config_from_toml(t);  // refuses a bad value before it is kept
    table_ = std::move(t);
  }
  py::object get(const std::string& key) const {
    const toml::node* n = table_.at_path(key).node();
    if (n) return to_python(*n);
    // Not set by the user: the resolved value (a default or a derived value).
    const toml::table resolved = resolved_table();
    n = resolved.at_path(key).node();
    if (!n) throw py::key_error(key);
    return to_python(*n);
  }
  py::object resolved() const { return to_python(resolved_table()); }
  std::string to_toml() const {
    std::ostringstream s;
    s << table_;
    return s.str();
  }

 private:
  // The resolved config as the CLI writes it, with the values of its [derived] table put
  // back in their sections (run.dt, contact.particle.tangential_damping, ...): every key at
  // the path docs/config.md gives it.
  toml::table resolved_table() const {
    toml::table t = toml::parse(config_to_string(resolved_config()));
    toml::node* derived = t.get("derived");
    if (!derived || !derived->is_table()) return t;
    const toml::table d = *derived->as_table();
    t.erase("derived");
    std::function<void(toml::table&, const toml::table&)> merge = [&](toml::table& into, const toml::table& from) {
      for (const auto& [k, v] : from) {
        if (v.is_table() && into.get(k) && into.get(k)->is_table()) {
          merge(*into.get(k)->as_table(), *v.as_table());
        } else {
          into.insert_or_assign(k, v);
        }
      }
    };
    merge(t, d);
    return t;
  }

  toml::table table_;
};

// SIGINT/SIGTERM go to granseg's stop flag while a run steps (it then checkpoints and stops),
// and back to Python's handlers after.
class StopHandlersDuringRun {
 public:
  StopHandlersDuringRun() : int_(std::signal(SIGINT, SIG_DFL)), term_(std::signal(SIGTERM, SIG_DFL)) {
    clear_stop_request();
    install_stop_handlers();
  }
  ~StopHandlersDuringRun() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
    clear_stop_request();
  }

 private:
  void (*int_)(int);
  void (*term_)(int);
};

py::dict run_into(const ConfigHandle& cfg, const std::filesystem::path& out, bool progress) {
  Config c = cfg.config();
  if (!progress) c.run.progress_interval = 0.0;
  nlohmann::json summary;
  {
    StopHandlersDuringRun handlers;
    py::gil_scoped_release released;
    summary = run_to_directory(c, out);
  }
  return py::module_::import("json").attr("loads")(summary.dump());
}

// A system stepped by hand: the scenario of a config with its observers (the containment
// guard among them), started; nothing is written.
class SystemHandle {
 public:
  explicit SystemHandle(const ConfigHandle& cfg) : sc_(build_scenario(cfg.config())) {
    observers_ = sc_.observer_list();
    for (Observer* o : observers_) o->start(*sc_.system);
  }
  void advance(std::uint64_t steps, const std::function<void(SystemHandle&)>& every_callback, std::uint64_t every) {
    if (every_callback && every == 0) throw py::value_error("advance: every must be > 0 with a callback");
    std::uint64_t done = 0;
    while (done < steps) {
      const std::uint64_t n = every_callback ? std::min(every, steps - done) : steps - done;
      {
        py::gil_scoped_release released;
        sc_.system->advance(n, observers_);
      }
      done += n;
      if (every_callback) every_callback(*this);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }
  // Full-step values, as copies in the store's current order (ids in `ids`); read-only.
  py::array_t<double> array3(const std::vector<double>& a, const std::vector<double>& b,
                             const std::vector<double>& c) const {
    py::array_t<double> out({static_cast<py::ssize_t>(a.size()), py::ssize_t{3}});
    auto m = out.mutable_unchecked<2>();
    for (std::size_t i = 0; i < a.size(); ++i) {
      m(i, 0) = a[i];
      m(i, 1) = b[i];
      m(i, 2) = c[i];
    }
    out.attr("flags").attr("writeable") = false;
    return out;
  }
  py::array_t<double> positions() const {
    const ParticleStore p = sc_.system->snapshot();
    return array3(p.x, p.y, p.z);
  }
  py::array_t<double> velocities() const {
    const ParticleStore p = sc_.system->snapshot();
    return array3(p.vx, p.vy, p.vz);
  }
  py::array_t<double> angular_velocities() const {
    const ParticleStore p = sc_.system->snapshot();
    return array3(p.wx, p.wy, p.wz);
  }
  py::array_t<std::uint32_t> ids() const {
    const auto id = sc_.system->positions().id;
    py::array_t<std::uint32_t> out(static_cast<py::ssize_t>(id.size()));
    std::copy(id.begin(), id.end(), out.mutable_data());
    out.attr("flags").attr("writeable") = false;
    return out;
  }
  py::dict energies() const {
    const System& s = *sc_.system;
    const EnergyLedger& l = s.ledger();
    py::dict d;
    d["kinetic_translational"] = s.kinetic_translational();
    d["kinetic_rotational"] = s.kinetic_rotational();
    d["elastic"] = l.elastic;
    d["potential_gravity"] = s.potential_gravity();
    d["work_by_walls"] = l.work_by_walls;
    d["dissipated"] = l.dissipated;
    return d;
  }
  const System& system() const { return *sc_.system; }

 private:
  Scenario sc_;
  std::vector<Observer*> observers_;
};

// The flux model (paper Eq. 10) on one window's F(N), as `granseg model` solves it.
py::dict flux_model(const std::vector<std::int64_t>& n, const std::vector<double>& rate,
                    const std::vector<double>& rate_stderr, double total, double duration, std::optional<double> n1,
                    const std::string& smooth, double sample_interval) {
  if (n.size() != rate.size() || (!rate_stderr.empty() && rate_stderr.size() != n.size()))
    throw py::value_error("flux_model: N, rate and rate_stderr must have the same length");
  std::vector<FluxPoint> points;
  for (std::size_t i = 0; i < n.size(); ++i)
    if (n[i] != 0) points.push_back({n[i], rate[i], rate_stderr.empty() ? 0.0 : rate_stderr[i]});
  const FluxFunction f(points, flux_smoothing_from(smooth));
  if (!(total > 0.0) || total > f.n_max())
    throw ConfigError("total", "must be in (0, " + std::to_string(f.n_max()) + "], the table's largest N");
  ModelOptions o;
  o.total = total;
  o.n1_initial = n1 ? *n1 : seeded_initial_n1(total);
  o.duration = duration;
  o.sample_interval = sample_interval;
  FluxModelRun r;
  {
    py::gil_scoped_release released;
    r = run_flux_model(f, o);
  }
  py::dict d;
  const auto first_max = supported_first_maximum(f, points);
  d["critical_total_N"] = first_max ? py::cast(2.0 * first_max->n) : py::none();
  d["t"] = py::array_t<double>(static_cast<py::ssize_t>(r.solution.t.size()), r.solution.t.data());
  d["N_1"] = py::array_t<double>(static_cast<py::ssize_t>(r.solution.n1.size()), r.solution.n1.data());
  d["eps_1"] = py::array_t<double>(static_cast<py::ssize_t>(r.eps1.size()), r.eps1.data());
  py::list fps;
  for (const FixedPoint& p : r.fixed_points) {
    py::dict q;
    q["N_1"] = p.n1;
    q["eps"] = p.eps;
    q["stability"] = to_string(p.stability);
    fps.append(q);
  }
  d["fixed_points"] = fps;
  d["segregation"] = py::module_::import("json").attr("loads")(segregation_json(r.segregation).dump());
  return d;
}

}  // namespace

PYBIND11_MODULE(_granseg, m) {
  m.doc() = "granseg's compiled core; use the granseg package";
  static py::exception<ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<ContainmentError> containment_error(m, "ContainmentError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      PyErr_SetObject(config_error.ptr(), py::make_tuple(e.what(), e.key(), e.message()).ptr());
    } catch (const RunInterrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });
  m.def("build_version", &build_version);

  py::class_<ConfigHandle>(m, "Config")
      .def(py::init(&ConfigHandle::from_dict), py::arg("values") = py::dict())
      .def_static("from_file", &ConfigHandle::from_file, py::arg("path"))
      .def("__setitem__", &ConfigHandle::set)
      .def("__getitem__", &ConfigHandle::get)
      .def("resolved", &ConfigHandle::resolved, "the fully resolved config (every default and derived value) as a dict")
      .def("to_toml", &ConfigHandle::to_toml, "the config as given (with the overrides), as TOML text");

  m.def("_flux_model", &flux_model, py::arg("n"), py::arg("rate"), py::arg("rate_stderr"), py::arg("total"),
        py::arg("duration"), py::arg("n1"), py::arg("smooth"), py::arg("sample_interval"));
  m.def(
      "segregation",
      [](const std::vector<double>& t, const std::vector<double>& eps1, double total, std::optional<double> crossings,
         double tau_level, double tau_window) {
        SegregationSettings s = segregation_settings_for(total);
        s.crossings = crossings;
        s.tau_level = tau_level;
        s.tau_window = tau_window;
        return py::module_::import("json").attr("loads")(segregation_json(analyze_segregation(t, eps1, s)).dump());
      },
      py::arg("t"), py::arg("eps_1"), py::arg("total"), py::arg("crossings") = py::none(),
      py::arg("tau_level") = SegregationSettings{}.tau_level, py::arg("tau_window") = SegregationSettings{}.tau_window,
      "the segregation analysis of an eps_1(t) series of N = total particles, by granseg's definitions "
      "(docs/statistics.md): what a double-cell run's summary.json holds; crossings: the window's crossings over "
      "the run, both ways (the time series' last crossings_12 + crossings_21), for the far-from-even bound; "
      "tau_level, tau_window: tau's level (a fraction of eps) and centred averaging window [s] (the brief's 0.9 "
      "and 5 s), other values to measure what the definition does; the window also sets the development times'");
  m.def("_run_into", &run_into, py::arg("config"), py::arg("out"), py::arg("progress"));

  py::class_<SystemHandle>(m, "System")
      .def(py::init<const ConfigHandle&>(), py::arg("config"))
      .def("advance", &SystemHandle::advance, py::arg("steps"), py::arg("callback") = nullptr, py::arg("every") = 0,
           "step `steps` times; with a callback, call it with the system every `every` steps")
      .def_property_readonly("positions", &SystemHandle::positions)
      .def_property_readonly("velocities", &SystemHandle::velocities)
      .def_property_readonly("angular_velocities", &SystemHandle::angular_velocities)
      .def_property_readonly("ids", &SystemHandle::ids)
      .def_property_readonly("time", [](const SystemHandle& s) { return s.system().time(); })
      .def_property_readonly("step", [](const SystemHandle& s) { return s.system().step_count(); })
      .def_property_readonly("dt", [](const SystemHandle& s) { return s.system().dt(); })
      .def("energies", &SystemHandle::energies);
}
