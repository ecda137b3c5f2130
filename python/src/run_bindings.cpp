// omnimapper._core._run(): runner::runMapping with the stock registry plus
// measurement plugins written in Python, and the RunSummary it returns.
//
// Threads and the GIL. runMapping runs on the caller's thread (its header
// says so; only a small watcher thread of its own runs beside it, and it
// never calls plugins). So _run releases the GIL for the whole run, and every
// place the run loop calls back into Python -- the plugin factory, start,
// process, flush, stop, the progress callback, and the destructor of a
// Python plugin -- re-acquires it (py::gil_scoped_acquire; re-entrant). The
// MapperContext a Python plugin calls is thread-safe, so a plugin may also
// call it from its own Python threads until stop().
//
// Errors. A Python exception in a plugin becomes that call's Status error,
// "python plugin '<name>': process: <exception>", which run.element_errors
// then treats like any plugin error (fail: the run stops and summary.status
// says why; skip: counted in element_errors). KeyboardInterrupt (Ctrl-C,
// seen through PyErr_CheckSignals at each progress report) and exceptions of
// the progress callback stop the run; the mapper still finishes and writes
// its outputs, then _run re-raises the exception.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "omnimapper/core/base/text_fields.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/config_plugins.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/runner/run_overrides.h"
#include "omnimapper/runner/run_record.h"

namespace omnimapper::python {

namespace {

// A Python object that the run loop may copy or drop without the GIL: the
// reference is released under the GIL.
class PyRef {
 public:
  explicit PyRef(py::object object) : object_(std::move(object)) {}
  ~PyRef() {
    py::gil_scoped_acquire gil;
    object_ = py::object();
  }
  PyRef(const PyRef&) = delete;
  PyRef& operator=(const PyRef&) = delete;
  const py::object& get() const { return object_; }

 private:
  py::object object_;
};

// What the run shares with its callbacks: the stop flag and the first
// exception that must stop the run and be re-raised.
struct RunState {
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> pending;  // accessed under the GIL
};

// "<Type>: <message>" of the current Python exception; stops the run and
// keeps the exception when it is a KeyboardInterrupt or SystemExit.
std::string describe(py::error_already_set& e, RunState* state) {
  // "ValueError: boom", without the traceback what() appends.
  std::string text = py::str(e.type().attr("__name__"));
  const std::string message = py::str(e.value());
  if (!message.empty()) text += ": " + message;
  if (state != nullptr && (e.matches(PyExc_KeyboardInterrupt) || e.matches(PyExc_SystemExit))) {
    state->stop.store(true);
    if (!state->pending) state->pending.emplace(std::move(e));
  }
  return text;
}

// ---- the context a Python plugin sees --------------------------------------

// omnimapper.MapperContext: MapperContext's calls with NumPy / Python values.
// Valid from start() until the plugin's stop(); afterwards every call raises.
class PyContext {
 public:
  PyContext(core::MapperContext* context, std::string plugin)
      : context_(context), plugin_(std::move(plugin)) {}

  void invalidate() { context_.store(nullptr); }
  void setCurrent(std::optional<core::Element> e) { current_ = std::move(e); }

  const std::string& plugin() const { return plugin_; }
  int dimension() const { return ctx().options().dimension; }

  core::Key symbolAt(const py::handle& stamp) {
    const core::Timestamp t = toTimestamp(stamp);
    return ctx().getSymbolAtTime(t);
  }

  py::object estimate(core::Key key) const {
    const auto v = ctx().estimate(key);
    if (!v) return py::none();
    return py::array_t<double>(v->value().size(), v->value().data());
  }

  py::object extrinsic(const std::string& sensor, const py::object& stamp) const {
    const core::SensorFrames& frames = ctx().sensorFrames();
    if (!frames.contains(sensor)) return py::none();
    const core::Timestamp t = stamp.is_none() ? core::Timestamp() : toTimestamp(stamp);
    return matrixToArray(valueOr(frames.T_base_sensor3(sensor, t)).matrix());
  }

  void addBetween(core::Key from, core::Key to, const py::object& z, const py::object& sigmas,
                  const py::object& information, const py::object& covariance,
                  const std::string& robust, bool loop_closure) {
    const std::string what = "add_between";
    const core::RobustKernel kernel = valueOr(core::RobustKernel::parse(robust));
    core::FactorPtr f;
    if (dimension() == 2) {
      const core::NoiseModel noise = noiseOf(what, 3, sigmas, information, covariance);
      f = std::make_shared<core::BetweenPose2Factor>(from, to, pose2Of(what, z), noise, kernel);
    } else {
      const core::NoiseModel noise = noiseOf(what, 6, sigmas, information, covariance);
      f = std::make_shared<core::BetweenPose3Factor>(from, to, pose3Of(what, z), noise, kernel);
    }
    add(what, std::move(f), loop_closure);
  }

  void addPrior(core::Key key, const py::object& z, const py::object& sigmas,
                const py::object& information, const py::object& covariance,
                const std::string& robust) {
    const std::string what = "add_prior";
    const core::RobustKernel kernel = valueOr(core::RobustKernel::parse(robust));
    const bool planar = dimension() == 2;
    const core::Variable value = planar ? core::Variable::fromPose2(pose2Of(what, z))
                                        : core::Variable::fromPose3(pose3Of(what, z));
    const core::NoiseModel noise = noiseOf(what, planar ? 3 : 6, sigmas, information, covariance);
    add(what, std::make_shared<core::PriorFactor>(key, value, noise, kernel), false);
  }

  void addPosition(core::Key key, const py::object& position, const py::object& lever_arm,
                   const py::object& sigmas, const py::object& information,
                   const py::object& covariance, const std::string& robust) {
    const std::string what = "add_position";
    const core::RobustKernel kernel = valueOr(core::RobustKernel::parse(robust));
    const int dim = dimension();
    const Eigen::VectorXd p = vectorOf(what + " position", position, dim);
    const Eigen::VectorXd lever = lever_arm.is_none()
                                      ? Eigen::VectorXd(Eigen::VectorXd::Zero(dim))
                                      : vectorOf(what + " lever_arm", lever_arm, dim);
    const core::NoiseModel noise = noiseOf(what, dim, sigmas, information, covariance);
    core::FactorPtr f;
    if (dim == 2) {
      f = std::make_shared<core::PositionFactor2>(key, Eigen::Vector2d(p), Eigen::Vector2d(lever),
                                                  noise, kernel);
    } else {
      f = std::make_shared<core::PositionFactor3>(key, Eigen::Vector3d(p), Eigen::Vector3d(lever),
                                                  noise, kernel);
    }
    add(what, std::move(f), false);
  }

 private:
  core::MapperContext& ctx() const {
    core::MapperContext* c = context_.load();
    if (c == nullptr) {
      raiseError("python plugin '" + plugin_ + "': the MapperContext is used after stop()");
    }
    return *c;
  }

  // Metadata: this plugin, and the element being processed (so the run loop
  // can release its raw data once the factor exists); the time is left to
  // the Mapper (the span of the factor's poses).
  void add(const std::string& what, core::FactorPtr factor, bool loop_closure) {
    core::FactorMetadata meta;
    meta.plugin = plugin_;
    meta.loop_closure = loop_closure;
    if (current_) meta.source_elements = {current_->id};
    const core::Status s = ctx().addFactor(std::move(factor), std::move(meta));
    if (!s) raiseError("python plugin '" + plugin_ + "': " + what + ": " + s.message());
  }

  Eigen::VectorXd vectorOf(const std::string& what, const py::handle& v, int n) const {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a || a.size() != n) {
      raiseError("python plugin '" + plugin_ + "': " + what + ": expected " + std::to_string(n) +
                 " numbers");
    }
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) out[i] = a.data()[i];
    if (!out.allFinite()) raiseError("python plugin '" + plugin_ + "': " + what + ": not finite");
    return out;
  }

  core::Pose2 pose2Of(const std::string& what, const py::handle& z) const {
    const Eigen::VectorXd v = vectorOf(what + " z (x, y, theta)", z, 3);
    return core::Pose2(v[0], v[1], v[2]);
  }

  // (tx, ty, tz, qx, qy, qz, qw) or a 4 x 4 matrix.
  core::Pose3 pose3Of(const std::string& what, const py::handle& z) const {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(z);
    if (a && a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
      Eigen::Matrix4d m;
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) m(i, j) = a.at(i, j);
      }
      if (!m.allFinite()) raiseError("python plugin '" + plugin_ + "': " + what + ": not finite");
      return core::Pose3::fromMatrix(m);
    }
    const Eigen::VectorXd v = vectorOf(what + " z (tx, ty, tz, qx, qy, qz, qw or 4 x 4)", z, 7);
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (q.norm() < 1e-9)
      raiseError("python plugin '" + plugin_ + "': " + what + ": zero quaternion");
    return core::Pose3(q, Eigen::Vector3d(v[0], v[1], v[2]));
  }

  // Exactly one of sigmas (n), information (n x n), covariance (n x n).
  core::NoiseModel noiseOf(const std::string& what, int n, const py::object& sigmas,
                           const py::object& information, const py::object& covariance) const {
    const int given = !sigmas.is_none() + !information.is_none() + !covariance.is_none();
    const std::string at = "python plugin '" + plugin_ + "': " + what + ": ";
    if (given != 1) raiseError(at + "give exactly one of sigmas, information, covariance");
    if (!sigmas.is_none()) {
      auto r = core::NoiseModel::fromSigmas(vectorOf(what + " sigmas", sigmas, n));
      if (!r.ok()) raiseError(at + r.error());
      return std::move(r).value();
    }
    const py::object& m = information.is_none() ? covariance : information;
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(m);
    if (!a || a.ndim() != 2 || a.shape(0) != n || a.shape(1) != n) {
      raiseError(at + "expected a " + std::to_string(n) + " x " + std::to_string(n) + " matrix");
    }
    Eigen::MatrixXd mat(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) mat(i, j) = a.at(i, j);
    }
    auto r = information.is_none() ? core::NoiseModel::fromCovariance(mat)
                                   : core::NoiseModel::fromInformation(mat);
    if (!r.ok()) raiseError(at + r.error());
    return std::move(r).value();
  }

  std::atomic<core::MapperContext*> context_;
  std::string plugin_;
  std::optional<core::Element> current_;
};

// ---- the adapter the run loop calls ----------------------------------------

class PyMeasurementPlugin : public core::MeasurementPlugin {
 public:
  PyMeasurementPlugin(std::string name, std::vector<std::string> sensors, py::object plugin,
                      bool needs_raw, std::shared_ptr<RunState> state)
      : name_(std::move(name)),
        sensors_(std::move(sensors)),
        plugin_(std::move(plugin)),
        needs_raw_(needs_raw),
        state_(std::move(state)) {}

  ~PyMeasurementPlugin() override {
    py::gil_scoped_acquire gil;
    ctx_object_ = py::object();
    plugin_ = py::object();
  }

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return sensors_; }
  bool needsRawData() const override { return needs_raw_; }

  core::Status start(core::MapperContext& context) override {
    py::gil_scoped_acquire gil;
    ctx_ = new PyContext(&context, name_);
    ctx_object_ = py::cast(ctx_, py::return_value_policy::take_ownership);
    return call("start", [&] { return plugin_.attr("start")(ctx_object_); });
  }

  core::Status process(const core::Element& element) override {
    py::gil_scoped_acquire gil;
    if (ctx_ == nullptr) return core::Status::Error(prefix("process") + "called before start()");
    ctx_->setCurrent(element);
    core::Status s = call("process", [&] { return plugin_.attr("process")(element, ctx_object_); });
    ctx_->setCurrent(std::nullopt);
    // Name the element as the built-in plugins do ("file:line: ...").
    if (!s) return core::Status::Error(elementLocation(element) + ": " + s.message());
    return s;
  }

  void flush() override {
    py::gil_scoped_acquire gil;
    if (core::Status s = call("flush", [&] { return plugin_.attr("flush")(); }); !s) warn(s);
  }

  void stop() override {
    py::gil_scoped_acquire gil;
    if (stopped_) return;
    stopped_ = true;
    if (core::Status s = call("stop", [&] { return plugin_.attr("stop")(); }); !s) warn(s);
    if (ctx_ != nullptr) ctx_->invalidate();
  }

 private:
  // flush() and stop() cannot fail: their errors become a RuntimeWarning
  // (which cannot fail either, even when warnings are turned into errors).
  static void warn(const core::Status& s) {
    try {
      py::module_::import("warnings").attr("warn")(s.message(), py::handle(PyExc_RuntimeWarning));
    } catch (py::error_already_set&) {
    }
  }

  std::string prefix(const char* method) const {
    return "python plugin '" + name_ + "': " + method + ": ";
  }

  // Calls the optional method `method` (process is required: checked at
  // creation); a Python exception becomes the Status error.
  template <typename F>
  core::Status call(const char* method, F&& f) {
    if (!py::hasattr(plugin_, method)) return core::Status::Ok();
    try {
      f();
      return core::Status::Ok();
    } catch (py::error_already_set& e) {
      return core::Status::Error(prefix(method) + describe(e, state_.get()));
    } catch (const std::exception& e) {
      return core::Status::Error(prefix(method) + e.what());
    }
  }

  std::string name_;
  std::vector<std::string> sensors_;
  py::object plugin_;
  bool needs_raw_;
  std::shared_ptr<RunState> state_;
  py::object ctx_object_;
  PyContext* ctx_ = nullptr;
  bool stopped_ = false;
};

// The factory registered for one Python plugin type: factory(name, params)
// must return an object with process(element, ctx).
core::PluginFactory<core::MeasurementPlugin> pythonFactory(const std::string& type,
                                                           std::shared_ptr<PyRef> factory,
                                                           std::shared_ptr<RunState> state) {
  return [type, factory, state](const std::string& name, const core::ParameterMap& params)
             -> core::Result<std::unique_ptr<core::MeasurementPlugin>> {
    py::gil_scoped_acquire gil;
    const std::string at = "python plugin '" + name + "' (type '" + type + "'): ";
    std::vector<std::string> sensors;
    core::ParameterMap rest(params.context());
    for (const std::string& key : params.keys()) {
      if (key == "sensors") {
        auto s = params.getString("sensors");
        if (!s.ok()) return core::Status::Error(at + s.error());
        sensors = core::splitList(*s);
      } else {
        rest.setValue(key, *params.find(key));
      }
    }
    if (sensors.empty()) {
      return core::Status::Error(at + "no sensors to subscribe to (set `sensors` in its entry)");
    }
    try {
      py::object plugin = factory->get()(name, parametersToDict(rest));
      if (!py::hasattr(plugin, "process") || !PyCallable_Check(plugin.attr("process").ptr())) {
        return core::Status::Error(at + "the factory returned " +
                                   std::string(py::str(py::repr(plugin))) +
                                   ", which has no process(element, ctx) method");
      }
      const bool needs_raw =
          py::hasattr(plugin, "needs_raw_data") ? plugin.attr("needs_raw_data").cast<bool>() : true;
      return std::unique_ptr<core::MeasurementPlugin>(std::make_unique<PyMeasurementPlugin>(
          name, std::move(sensors), std::move(plugin), needs_raw, state));
    } catch (py::error_already_set& e) {
      return core::Status::Error(at + describe(e, state.get()));
    } catch (const py::cast_error& e) {
      return core::Status::Error(at + "needs_raw_data must be a bool (" + e.what() + ")");
    }
  };
}

// ---- run --------------------------------------------------------------------

struct RunArgs {
  py::object config;  // path, or None when yaml is given
  std::optional<std::string> yaml;
  std::string base_dir;
  runner::RunOverrides overrides;
  py::dict plugins;     // type -> factory
  py::object progress;  // callable(dict) or None
};

io::Config loadConfig(const RunArgs& a) {
  if (a.yaml) {
    io::Config c = valueOr(io::parseConfig(*a.yaml, "<yaml>", a.base_dir));
    check(runner::applyOverrides(a.overrides, "python", &c));
    return c;
  }
  const std::string path = py::str(py::module_::import("os").attr("fspath")(a.config));
  return valueOr(runner::loadRunConfig(path, a.overrides, "python"));
}

py::dict progressDict(const runner::RunProgress& p) {
  py::dict d;
  d["elements"] = p.elements;
  d["t"] = core::secondsBetween(p.first_stamp, p.stamp);
  d["fraction"] = p.fraction ? py::object(py::float_(*p.fraction)) : py::object(py::none());
  d["poses"] = p.poses;
  d["wall_time_s"] = p.wall_time_s;
  d["done"] = p.done;
  return d;
}

runner::RunSummary run(const RunArgs& a) {
  const io::Config config = loadConfig(a);
  auto state = std::make_shared<RunState>();

  core::PluginRegistry registry;
  check(plugins::registerBuiltinPlugins(registry));
  // The config's own plugin_modules (every stock type is linked in here, so
  // the catalog of stock modules stays empty).
  core::PluginCatalog modules;
  check(runner::loadConfigPlugins(config, registry, modules));
  for (const auto& [type, factory] : a.plugins) {
    const std::string name = py::str(type);
    if (!PyCallable_Check(factory.ptr())) {
      raiseError("plugins['" + name + "']: expected a class or factory callable(name, params)");
    }
    check(registry.registerMeasurementPlugin(
        name,
        pythonFactory(name, std::make_shared<PyRef>(py::reinterpret_borrow<py::object>(factory)),
                      state)));
  }

  runner::RunControl control;
  control.stop = &state->stop;
  control.progress_period_s = 0.2;
  auto progress = std::make_shared<PyRef>(a.progress);
  control.on_progress = [state, progress](const runner::RunProgress& p) {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress->get().is_none()) progress->get()(progressDict(p));
    } catch (py::error_already_set& e) {
      state->stop.store(true);
      if (!state->pending) state->pending.emplace(std::move(e));
    }
  };

  core::Result<runner::RunSummary> summary = core::Status::Error("not run");
  {
    py::gil_scoped_release release;
    summary = runner::runMapping(config, registry, control);
  }
  if (state->pending) {
    py::error_already_set e = std::move(*state->pending);
    state->pending.reset();
    throw e;  // pybind11 restores it as the Python exception
  }
  return valueOr(std::move(summary));
}

}  // namespace

void bindRun(py::module_& m) {
  PYBIND11_NUMPY_DTYPE(runner::CommitRecord, stamp_s, wall_s, update_ms, chi2, iterations, poses,
                       batch);

  py::class_<PyContext>(m, "MapperContext",
                        "What a Python measurement plugin may ask of the mapper (valid from "
                        "start() until stop()). Stamps: Timestamp, or seconds.")
      .def_property_readonly("plugin", &PyContext::plugin, "the plugin's instance name")
      .def_property_readonly("dimension", &PyContext::dimension, "2 (Pose2 map) or 3 (Pose3)")
      .def("get_symbol_at_time", &PyContext::symbolAt, py::arg("stamp"),
           "The pose key of T_world_base at `stamp`, created on first request.")
      .def("estimate", &PyContext::estimate, py::arg("key"),
           "The latest estimate of a variable (Pose2 x, y, theta / Pose3 tx..qw), or None.")
      .def("sensor_extrinsic", &PyContext::extrinsic, py::arg("sensor"),
           py::arg("stamp") = py::none(), "T_base_sensor (4 x 4) of a configured sensor, or None.")
      .def("add_between", &PyContext::addBetween, py::arg("from_key"), py::arg("to_key"),
           py::arg("z"), py::kw_only(), py::arg("sigmas") = py::none(),
           py::arg("information") = py::none(), py::arg("covariance") = py::none(),
           py::arg("robust") = "none", py::arg("loop_closure") = false,
           "A relative pose z = T_from^-1 T_to: (x, y, theta) in 2D, (tx, ty, tz, qx, qy, qz, qw) "
           "or 4 x 4 in 3D. Noise: sigmas (3 / 6, tangent order) or an information / covariance "
           "matrix.")
      .def("add_prior", &PyContext::addPrior, py::arg("key"), py::arg("z"), py::kw_only(),
           py::arg("sigmas") = py::none(), py::arg("information") = py::none(),
           py::arg("covariance") = py::none(), py::arg("robust") = "none",
           "An absolute pose T_world_base, noise as add_between.")
      .def("add_position", &PyContext::addPosition, py::arg("key"), py::arg("position"),
           py::kw_only(), py::arg("lever_arm") = py::none(), py::arg("sigmas") = py::none(),
           py::arg("information") = py::none(), py::arg("covariance") = py::none(),
           py::arg("robust") = "none",
           "A world position (2 / 3 numbers, metres) of a point at lever_arm in the base frame "
           "(a GPS antenna): the gps plugin's PositionFactor.");

  py::class_<runner::RunSummary>(m, "RunSummary", "What runMapping reports at the end of a run.")
      .def_property_readonly("ok", [](const runner::RunSummary& s) { return s.status.ok(); })
      .def_property_readonly(
          "status", [](const runner::RunSummary& s) { return s.status.message(); },
          "'' when the run completed, else the runtime error that stopped it")
      .def_readonly("interrupted", &runner::RunSummary::interrupted)
      .def_readonly("elements_read", &runner::RunSummary::elements_read)
      .def_readonly("elements_dispatched", &runner::RunSummary::elements_dispatched)
      .def_readonly("element_errors", &runner::RunSummary::element_errors)
      .def_readonly("poses", &runner::RunSummary::poses)
      .def_readonly("factors", &runner::RunSummary::factors)
      .def_readonly("factors_by_plugin", &runner::RunSummary::factors_by_plugin)
      .def_readonly("loop_closures", &runner::RunSummary::loop_closures)
      .def_readonly("poses_unconnected", &runner::RunSummary::poses_unconnected)
      .def_readonly("final_chi2", &runner::RunSummary::final_chi2)
      .def_readonly("optimisation_time_s", &runner::RunSummary::optimisation_time_s)
      .def_readonly("wall_time_s", &runner::RunSummary::wall_time_s)
      .def_readonly("peak_memory_kb", &runner::RunSummary::peak_memory_kb)
      .def_readonly("raw_peak_bytes", &runner::RunSummary::raw_peak_bytes)
      .def_readonly("budget_refusals", &runner::RunSummary::budget_refusals)
      .def_property_readonly(
          "dataset_time",
          [](const runner::RunSummary& s) {
            return py::make_tuple(s.dataset_time.start, s.dataset_time.end);
          },
          "(first, last) element stamps")
      .def_property_readonly("output_dir",
                             [](const runner::RunSummary& s) { return s.output_dir.string(); })
      .def_property_readonly(
          "trajectory", [](const runner::RunSummary& s) { return trajectoryToArray(s.trajectory); },
          "the final optimised trajectory, N x 8 (t, x, y, z, qx, qy, qz, qw)")
      .def_property_readonly(
          "history",
          [](const runner::RunSummary& s) {
            return py::array_t<runner::CommitRecord>(static_cast<py::ssize_t>(s.history.size()),
                                                     s.history.data());
          },
          "every backend update as a structured array: stamp_s, wall_s, update_ms, chi2, "
          "iterations, poses, batch (the last row is the final batch)")
      .def_property_readonly("ground_truth_path",
                             [](const runner::RunSummary& s) -> py::object {
                               if (!s.ground_truth_path) return py::none();
                               return py::str(s.ground_truth_path->string());
                             })
      .def_property_readonly(
          "ground_truth",
          [](const runner::RunSummary& s) -> py::object {
            if (!s.ground_truth) return py::none();
            const auto& g = *s.ground_truth;
            py::dict d;
            d["written"] = g.written.string();
            d["pairs"] = g.pairs;
            d["ate_rmse_m"] = g.ate_rmse_m;
            d["rpe_rmse_m"] = g.rpe_rmse_m;
            d["rpe_rot_deg"] = g.rpe_rot_deg;
            return std::move(d);
          },
          "{written, pairs, ate_rmse_m, rpe_rmse_m, rpe_rot_deg} when the reader has a reference")
      .def_readonly("ground_truth_error", &runner::RunSummary::ground_truth_error)
      .def_property_readonly(
          "mapper",
          [](const runner::RunSummary& s) {
            // The same keys summary.json holds (runner::summaryJson), so the
            // two never drift apart.
            auto json = runner::summaryJson(s);
            if (!json.ok()) throw std::runtime_error(json.error());
            return py::module_::import("json").attr("loads")(*json)["mapper"];
          },
          "the Mapper's counters (core::MapperStatistics)")
      .def("__str__", &runner::formatSummary);

  m.def(
      "_run",
      [](const py::object& config, const py::object& yaml, const py::object& base_dir,
         const py::object& dataset, const py::object& output, const py::object& rate, bool fast,
         const py::object& start, const py::object& end, const std::string& log_level,
         const py::dict& plugins, const py::object& progress) {
        RunArgs a;
        a.config = config;
        auto fspath = py::module_::import("os").attr("fspath");
        if (!yaml.is_none()) a.yaml = yaml.cast<std::string>();
        if (config.is_none() == yaml.is_none()) raiseError("give exactly one of config, yaml");
        if (!base_dir.is_none()) a.base_dir = py::str(fspath(base_dir));
        if (!dataset.is_none()) a.overrides.dataset = std::string(py::str(fspath(dataset)));
        if (!output.is_none()) a.overrides.output_dir = std::string(py::str(fspath(output)));
        if (!rate.is_none()) a.overrides.rate = rate.cast<double>();
        a.overrides.fast = fast;
        if (!start.is_none()) a.overrides.start_s = start.cast<double>();
        if (!end.is_none()) a.overrides.end_s = end.cast<double>();
        a.overrides.log_level = log_level;
        a.plugins = plugins;
        a.progress = progress;
        return run(a);
      },
      py::arg("config"), py::kw_only(), py::arg("yaml") = py::none(),
      py::arg("base_dir") = py::none(), py::arg("dataset") = py::none(),
      py::arg("output") = py::none(), py::arg("rate") = py::none(), py::arg("fast") = false,
      py::arg("start") = py::none(), py::arg("end") = py::none(), py::arg("log_level") = "",
      py::arg("plugins") = py::dict(), py::arg("progress") = py::none(),
      "runner::runMapping; use omnimapper.run().");
}

}  // namespace omnimapper::python
