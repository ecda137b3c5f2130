// omnimapper._core._evaluate(): the evaluation behind `omnimapper eval`,
// for omnimapper.eval (python/omnimapper/eval.py).
//
// Two file paths go through runner::evaluateFiles, the CLI's own function,
// with the options the CLI builds from the same flags, so the JSON is the
// CLI's byte for byte. A NumPy trajectory (N x 8, TUM order) is used as it
// is, a path beside it is read with io::readTrajectory as evaluateFiles
// reads it, and eval::evaluate runs on the pair; its JSON is the same
// function's. Array stamps are float seconds: near Unix epochs a double holds
// them to ~0.25 us, far below the association tolerance (max_diff, 10 ms).
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/runner/evaluate_files.h"

namespace omnimapper::python {

namespace {

bool isPath(const py::handle& v) {
  return py::isinstance<py::str>(v) ||
         py::isinstance(v, py::module_::import("os").attr("PathLike"));
}

std::string pathOf(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p));
}

// The CLI's own flag -> option mapping (runner::optionsFromFlags), so that
// the same keywords mean what the same flags mean.
runner::EvaluateFilesOptions optionsOf(const runner::EvaluateFlags& flags,
                                       std::vector<std::string>* notes) {
  runner::EvaluateFilesOptions o = valueOr(runner::optionsFromFlags(flags));
  o.on_note = [notes](const std::string& note) { notes->push_back(note); };
  return o;
}

py::array_t<double> secondsArray(const std::vector<core::Timestamp>& stamps) {
  py::array_t<double> a(static_cast<py::ssize_t>(stamps.size()));
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    a.mutable_at(static_cast<py::ssize_t>(i)) = stamps[i].toSeconds();
  }
  return a;
}

py::dict errorArrays(const std::vector<core::Timestamp>& stamps, const std::vector<double>& t,
                     const std::vector<double>& r) {
  py::dict d;
  d["stamps"] = secondsArray(stamps);
  d["translation_errors"] = py::array_t<double>(static_cast<py::ssize_t>(t.size()), t.data());
  d["rotation_errors_deg"] = py::array_t<double>(static_cast<py::ssize_t>(r.size()), r.data());
  return d;
}

py::array_t<double> posesArray(const std::vector<core::Timestamp>& stamps,
                               const std::vector<core::Pose3>& poses) {
  core::Trajectory t;
  for (std::size_t i = 0; i < poses.size(); ++i) check(t.append(stamps[i], poses[i]));
  return trajectoryToArray(t);
}

core::Trajectory trajectoryOf(const py::handle& v, io::TrajectoryFormat format,
                              const std::string& times, io::OrderPolicy order,
                              const std::string& what) {
  if (!isPath(v)) return arrayToTrajectory(v, what);
  io::TrajectoryReadOptions read;
  read.format = format;
  read.order_policy = order;
  read.kitti_times = times;
  return valueOr(io::readTrajectory(pathOf(v), read));
}

// (the `eval --json` document as a dict, the per-pose details, the notes).
py::tuple evaluate(const py::object& gt, const py::object& est, const runner::EvaluateFlags& args) {
  std::vector<std::string> notes;
  runner::EvaluateFilesOptions o = optionsOf(args, &notes);
  py::dict details;
  if (isPath(gt) && isPath(est)) {
    o.reference = pathOf(gt);
    o.estimate = pathOf(est);
    const runner::EvaluateFilesReport r = valueOr(runner::evaluateFiles(o));
    if (r.relations) {
      details["relations"] =
          errorArrays(r.relation_error.stamps, r.relation_error.translation_errors,
                      r.relation_error.rotation_errors_deg);
    } else {
      const eval::EvaluationResult& e = r.evaluation;
      details["ape"] =
          errorArrays(e.ape.stamps, e.ape.translation_errors, e.ape.rotation_errors_deg);
      details["rpe"] =
          errorArrays(e.rpe.stamps, e.rpe.translation_errors, e.rpe.rotation_errors_deg);
      details["reference"] = posesArray(e.matched.stamps, e.matched.gt);
      details["aligned"] = posesArray(e.matched.stamps, e.matched.est);
    }
    std::vector<std::string> plots;
    for (const auto& p : r.plots) plots.push_back(p.string());
    details["plots"] = plots;
    return py::make_tuple(parseJson(valueOr(runner::toJson(r, o))), details, notes);
  }
  if (o.referenceIsRelations() && isPath(gt)) {
    raiseError("a .relations reference needs the estimate as a file path too");
  }
  if (!o.plot_dir.empty()) raiseError("plot= needs both trajectories as file paths");
  const core::Trajectory g = trajectoryOf(gt, o.reference_format, args.gt_times, o.order, "gt");
  const core::Trajectory e = trajectoryOf(est, o.estimate_format, args.est_times, o.order, "est");
  const eval::EvaluationResult r = valueOr(eval::evaluate(g, e, o.evaluation));
  details["ape"] = errorArrays(r.ape.stamps, r.ape.translation_errors, r.ape.rotation_errors_deg);
  details["rpe"] = errorArrays(r.rpe.stamps, r.rpe.translation_errors, r.rpe.rotation_errors_deg);
  details["reference"] = posesArray(r.matched.stamps, r.matched.gt);
  details["aligned"] = posesArray(r.matched.stamps, r.matched.est);
  details["plots"] = py::list();
  return py::make_tuple(parseJson(valueOr(eval::toJson(r, o.evaluation))), details, notes);
}

}  // namespace

void bindEval(py::module_& m) {
  m.def(
      "_evaluate",
      [](const py::object& gt, const py::object& est, const std::string& align, double delta,
         const std::string& delta_unit, const std::string& order, double max_diff,
         std::size_t align_first_n, bool all_pairs, double rel_tolerance, bool pairs_from_gt,
         const std::string& format, const std::string& gt_format, const py::object& gt_times,
         const py::object& est_times, double offset, bool interpolate, const py::object& plot) {
        runner::EvaluateFlags a;
        a.align = align;
        a.delta = delta;
        a.delta_unit = delta_unit;
        a.order = order;
        a.max_diff = max_diff;
        a.align_first_n = align_first_n;
        a.all_pairs = all_pairs;
        a.rel_tolerance = rel_tolerance;
        a.pairs_from_gt = pairs_from_gt;
        a.format = format;
        a.gt_format = gt_format;
        if (!gt_times.is_none()) a.gt_times = pathOf(gt_times);
        if (!est_times.is_none()) a.est_times = pathOf(est_times);
        a.offset = offset;
        a.interpolate = interpolate;
        if (!plot.is_none()) a.plot_dir = pathOf(plot);
        return evaluate(gt, est, a);
      },
      py::arg("gt"), py::arg("est"), py::kw_only(), py::arg("align") = "se3",
      py::arg("delta") = 1.0, py::arg("delta_unit") = "frames", py::arg("order") = "fail",
      py::arg("max_diff") = 0.01, py::arg("align_first_n") = 0, py::arg("all_pairs") = false,
      py::arg("rel_tolerance") = 0.1, py::arg("pairs_from_gt") = false, py::arg("format") = "auto",
      py::arg("gt_format") = "auto", py::arg("gt_times") = py::none(),
      py::arg("est_times") = py::none(), py::arg("offset") = 0.0, py::arg("interpolate") = false,
      py::arg("plot") = py::none(),
      "(eval --json as a dict, per-pose details, notes); use omnimapper.eval.evaluate/ape/rpe.");
}

}  // namespace omnimapper::python
