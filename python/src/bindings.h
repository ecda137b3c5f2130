// The pieces of the omnimapper Python module (python/src/*.cpp) and the
// conversions they share. Private to the module: nothing outside python/
// includes it.
//
// Conventions of the whole module (docs/python.md):
//   - numbers are SI units: seconds, metres, radians (degrees only where the
//     CLI's JSON says rot_deg);
//   - a trajectory is a float64 NumPy array N x 8, one row per pose
//     (t, x, y, z, qx, qy, qz, qw) in TUM order: t in seconds, the pose
//     T_world_body;
//   - exact stamps are omnimapper.Timestamp (int64 nanoseconds); a plain
//     number is seconds;
//   - a library error (core::Status) is raised as omnimapper.Error (a
//     RuntimeError subclass) with the library's message.
//
// The GIL: every function here is called with the GIL held, unless its
// comment says otherwise.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/plugin/parameter_map.h"

namespace omnimapper::python {

namespace py = pybind11;

/// Raises omnimapper.Error with `message`.
[[noreturn]] void raiseError(const std::string& message);
/// Raises omnimapper.Error when `status` failed.
void check(const core::Status& status);
/// The value of `result`, or omnimapper.Error with its message.
template <typename T>
T valueOr(core::Result<T> result) {
  if (!result.ok()) raiseError(result.error());
  return std::move(result).value();
}

/// A trajectory as the N x 8 float64 array described above.
py::array_t<double> trajectoryToArray(const core::Trajectory& trajectory);
/// The inverse: rows must have strictly increasing stamps and finite values;
/// quaternions are normalised. Errors (omnimapper.Error) name the row.
core::Trajectory arrayToTrajectory(const py::handle& array, const std::string& what);

/// A copy of `m` as a rows x cols float64 array (Eigen is column-major,
/// NumPy's default row-major: the strides say which).
py::array_t<double> matrixToArray(const Eigen::MatrixXd& m);

/// A Timestamp from an omnimapper.Timestamp (exact) or a number (seconds).
core::Timestamp toTimestamp(const py::handle& value);

/// Plugin or reader parameters from a dict: bool, int, float and str map to
/// the ParameterMap types; a list of numbers to a list of doubles; a list of
/// strings to the comma-separated names the YAML layer makes of one.
/// Errors name the key and its Python type.
core::ParameterMap dictToParameters(const py::dict& params, const std::string& context);
/// The inverse, for handing a config's parameters to a Python plugin.
py::dict parametersToDict(const core::ParameterMap& params);

/// "file:line" when the element's location has a line, else
/// ElementLocation::toString() -- how the plugins name an element in errors.
std::string elementLocation(const core::Element& element);

/// json.loads(text): the reports are the CLI's JSON, parsed by Python, so the
/// numbers are bit-identical to what `omnimapper ... --json` prints.
py::object parseJson(const std::string& text);

// One function per part of the module, each defining its names in `m`.
void bindCore(py::module_& m);      ///< Timestamp, Key, Error
void bindRead(py::module_& m);      ///< read(), Reader, Element
void bindOptimize(py::module_& m);  ///< optimize(), read_graph(), PoseGraph
void bindEval(py::module_& m);      ///< _eval.evaluate()
void bindRun(py::module_& m);       ///< _run(), RunSummary, MapperContext

}  // namespace omnimapper::python
