// omnimapper.optimize() and omnimapper.read_graph(): runner::optimizeGraph /
// optimizeGraphFile with the options of `omnimapper optimize`, and the report
// as the dict `omnimapper optimize --json` prints (the same toJson, parsed by
// Python's json module, so equal numbers are bit-identical).
//
// The optimisation runs with the GIL released: it touches no Python object,
// and other Python threads keep running while Ceres works.
#include <pybind11/stl.h>

#include <filesystem>
#include <string>

#include "bindings.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/runner/optimize_graph.h"

namespace omnimapper::python {

namespace {

std::string pathOf(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p));
}

py::array_t<double> variableArray(const core::Variable& v) {
  return py::array_t<double>(v.value().size(), v.value().data());
}

// {vertex id: pose array}, Pose2 (x, y, theta) or Pose3 (tx, ty, tz, qx, qy, qz, qw).
py::dict valuesDict(const core::Values& values) {
  py::dict d;
  for (const auto& [key, variable] : values) d[py::int_(key.index())] = variableArray(variable);
  return d;
}

// The options `omnimapper optimize` builds from its flags; None keeps the
// library default, as an absent flag does.
struct OptimizeArgs {
  std::string mode = "batch";
  std::string init = "auto";
  std::string robust = "none";
  std::string solver = "lm";
  py::object max_iterations, window, batch_every, relinearize_threshold, loop_span_chi2, auto_batch,
      function_tolerance, threads;
};

template <typename T>
void setIf(const py::object& value, T* field) {
  if (!value.is_none()) *field = value.cast<T>();
}

runner::OptimizeOptions optionsOf(const OptimizeArgs& a) {
  runner::OptimizeOptions o;
  o.mode = valueOr(runner::parseOptimizeMode(a.mode));
  o.init = valueOr(runner::parseInitialGuess(a.init));
  o.kernel = valueOr(core::RobustKernel::parse(a.robust));
  o.backend.solver = valueOr(core::parseSolverType(a.solver));
  core::BackendOptions& b = o.backend;
  setIf(a.max_iterations, &b.max_iterations);
  setIf(a.window, &b.window_size);
  setIf(a.batch_every, &b.batch_every);
  setIf(a.relinearize_threshold, &b.relinearize_threshold);
  setIf(a.loop_span_chi2, &b.loop_span_chi2_per_dim);
  setIf(a.auto_batch, &b.auto_batch_tolerance);
  setIf(a.function_tolerance, &b.function_tolerance);
  setIf(a.threads, &b.num_threads);
  check(o.validate());
  return o;
}

py::dict reportDict(const runner::OptimizeReport& report) {
  py::dict d = parseJson(valueOr(runner::toJson(report)));
  d["dimension"] = report.dimension;
  d["output"] = report.output;
  d["estimates"] = valuesDict(report.estimates);
  return d;
}

core::PoseGraph readGraph(const py::handle& path, bool repair_information) {
  io::GraphReadOptions read;
  if (repair_information) read.information_policy = io::InformationPolicy::kRepair;
  const std::string file = pathOf(path);
  core::Result<core::PoseGraph> graph = core::Status::Error("not read");
  {
    py::gil_scoped_release release;
    graph = io::readGraphFile(file, read);
  }
  return valueOr(std::move(graph));
}

py::dict optimize(const py::object& graph_or_path, const py::object& output,
                  bool repair_information, const OptimizeArgs& args) {
  const runner::OptimizeOptions options = optionsOf(args);
  const std::string out = output.is_none() ? std::string() : pathOf(output);
  core::Result<runner::OptimizeReport> report = core::Status::Error("not run");
  if (py::isinstance<core::PoseGraph>(graph_or_path)) {
    const auto& graph = graph_or_path.cast<const core::PoseGraph&>();
    {
      py::gil_scoped_release release;
      report = runner::optimizeGraph(graph, options);
      if (report.ok() && !out.empty()) {
        if (core::Status s = io::writeG2o(out, graph, &report->estimates); !s) {
          report = s;
        } else {
          report->output = out;
        }
      }
    }
  } else {
    io::GraphReadOptions read;
    if (repair_information) read.information_policy = io::InformationPolicy::kRepair;
    const std::string input = pathOf(graph_or_path);
    py::gil_scoped_release release;
    report = runner::optimizeGraphFile(input, read, options, out);
  }
  return reportDict(valueOr(std::move(report)));
}

}  // namespace

void bindOptimize(py::module_& m) {
  py::class_<core::PoseGraph>(m, "PoseGraph",
                              "A g2o / TORO pose graph (read_graph); vertex n is the key x<n>.")
      .def_readonly("dimension", &core::PoseGraph::dimension, "2 (SE(2)) or 3 (SE(3))")
      .def_property_readonly("vertices",
                             [](const core::PoseGraph& g) { return g.vertexIds().size(); })
      .def_property_readonly("edges", [](const core::PoseGraph& g) { return g.edges.size(); })
      .def_readonly("fixed", &core::PoseGraph::fixed, "ids of the vertices held constant (FIX)")
      .def_property_readonly(
          "initial", [](const core::PoseGraph& g) { return valuesDict(g.initial); },
          "the file's initial guess {id: pose array}; may be partial")
      .def_property_readonly(
          "edge_list",
          [](const core::PoseGraph& g) {
            py::list out;
            for (const core::PoseGraphEdge& e : g.edges) {
              py::dict d;
              d["from"] = e.from;
              d["to"] = e.to;
              d["information"] = matrixToArray(e.information);
              out.append(d);
            }
            return out;
          },
          "[{'from', 'to', 'information'}] in file order")
      .def("__repr__", [](const core::PoseGraph& g) {
        return "<omnimapper.PoseGraph " + std::to_string(g.dimension) + "D, " +
               std::to_string(g.vertexIds().size()) + " vertices, " +
               std::to_string(g.edges.size()) + " edges>";
      });

  m.def("read_graph", &readGraph, py::arg("path"), py::kw_only(),
        py::arg("repair_information") = false, "Reads a g2o or TORO graph (plain, .gz or .bz2).");

  m.def(
      "optimize",
      [](const py::object& graph, const py::object& output, const std::string& mode,
         const std::string& init, const std::string& robust, const std::string& solver,
         const py::object& max_iterations, const py::object& window, const py::object& batch_every,
         const py::object& relinearize_threshold, const py::object& loop_span_chi2,
         const py::object& auto_batch, const py::object& function_tolerance,
         const py::object& threads, bool repair_information) {
        OptimizeArgs a;
        a.mode = mode;
        a.init = init;
        a.robust = robust;
        a.solver = solver;
        a.max_iterations = max_iterations;
        a.window = window;
        a.batch_every = batch_every;
        a.relinearize_threshold = relinearize_threshold;
        a.loop_span_chi2 = loop_span_chi2;
        a.auto_batch = auto_batch;
        a.function_tolerance = function_tolerance;
        a.threads = threads;
        return optimize(graph, output, repair_information, a);
      },
      py::arg("graph"), py::kw_only(), py::arg("output") = py::none(), py::arg("mode") = "batch",
      py::arg("init") = "auto", py::arg("robust") = "none", py::arg("solver") = "lm",
      py::arg("max_iterations") = py::none(), py::arg("window") = py::none(),
      py::arg("batch_every") = py::none(), py::arg("relinearize_threshold") = py::none(),
      py::arg("loop_span_chi2") = py::none(), py::arg("auto_batch") = py::none(),
      py::arg("function_tolerance") = py::none(), py::arg("threads") = py::none(),
      py::arg("repair_information") = false,
      "Optimises a pose graph (a path or a PoseGraph) as `omnimapper optimize` does; the keyword "
      "arguments are its flags. Returns the `optimize --json` report as a dict, plus "
      "'dimension', 'output' and 'estimates' {vertex id: pose array}.");
}

}  // namespace omnimapper::python
