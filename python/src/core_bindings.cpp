// omnimapper.Timestamp, omnimapper.Key, omnimapper.Error and the conversions
// every other part of the module uses (bindings.h).
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include <cmath>
#include <functional>
#include <vector>

#include "bindings.h"
#include "omnimapper/core/graph/key.h"

namespace omnimapper::python {

namespace {

// Set once by bindCore(); the exception type lives as long as the module.
PyObject* g_error_type = nullptr;

}  // namespace

void raiseError(const std::string& message) {
  PyErr_SetString(g_error_type != nullptr ? g_error_type : PyExc_RuntimeError, message.c_str());
  throw py::error_already_set();
}

void check(const core::Status& status) {
  if (!status.ok()) raiseError(status.message());
}

py::array_t<double> trajectoryToArray(const core::Trajectory& trajectory) {
  py::array_t<double> out({static_cast<py::ssize_t>(trajectory.size()), py::ssize_t{8}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const core::Pose3& p = trajectory.pose(i);
    const auto r = static_cast<py::ssize_t>(i);
    a(r, 0) = trajectory.stamp(i).toSeconds();
    a(r, 1) = p.translation().x();
    a(r, 2) = p.translation().y();
    a(r, 3) = p.translation().z();
    a(r, 4) = p.rotation().x();
    a(r, 5) = p.rotation().y();
    a(r, 6) = p.rotation().z();
    a(r, 7) = p.rotation().w();
  }
  return out;
}

core::Trajectory arrayToTrajectory(const py::handle& array, const std::string& what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a || a.ndim() != 2 || a.shape(1) != 8) {
    raiseError(what + ": expected an N x 8 array (t, x, y, z, qx, qy, qz, qw) or a file path");
  }
  const auto v = a.unchecked<2>();
  std::vector<core::StampedPose3> poses;
  poses.reserve(static_cast<std::size_t>(v.shape(0)));
  for (py::ssize_t r = 0; r < v.shape(0); ++r) {
    for (py::ssize_t c = 0; c < 8; ++c) {
      if (!std::isfinite(v(r, c))) {
        raiseError(what + ": row " + std::to_string(r) + ", column " + std::to_string(c) +
                   " is not finite");
      }
    }
    // As io::readTrajectory reads a TUM line (trajectory_file.cpp): a norm off
    // 1 by more than 1e-2 is a mistake (column order), else divided out the
    // same way, so that an array and its TUM file give the same bits.
    const double w = v(r, 7), x = v(r, 4), y = v(r, 5), z = v(r, 6);
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    if (!(std::abs(n - 1.0) <= 1e-2)) {
      raiseError(what + ": row " + std::to_string(r) + ": quaternion norm is " + std::to_string(n) +
                 ", expected a unit quaternion (columns t, x, y, z, qx, qy, qz, qw)");
    }
    poses.push_back({core::Timestamp::fromSeconds(v(r, 0)),
                     core::Pose3(Eigen::Quaterniond(w / n, x / n, y / n, z / n),
                                 Eigen::Vector3d(v(r, 1), v(r, 2), v(r, 3)))});
  }
  auto t = core::Trajectory::fromPoses(std::move(poses));
  if (!t.ok()) raiseError(what + ": " + t.error());
  return std::move(t).value();
}

py::array_t<double> matrixToArray(const Eigen::MatrixXd& m) {
  const auto d = static_cast<py::ssize_t>(sizeof(double));
  return py::array_t<double>({m.rows(), m.cols()}, {d, d * m.rows()}, m.data());
}

core::Timestamp toTimestamp(const py::handle& value) {
  if (py::isinstance<core::Timestamp>(value)) return value.cast<core::Timestamp>();
  if (py::isinstance<py::bool_>(value) || !PyNumber_Check(value.ptr())) {
    raiseError("expected an omnimapper.Timestamp or a number of seconds, got " +
               std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  const double s = value.cast<double>();
  if (!std::isfinite(s)) raiseError("a stamp must be finite, got " + std::to_string(s));
  return core::Timestamp::fromSeconds(s);
}

core::ParameterMap dictToParameters(const py::dict& params, const std::string& context) {
  core::ParameterMap out(context);
  for (const auto& [k, v] : params) {
    const std::string key = py::str(k);
    const std::string where = context + "." + key;
    if (py::isinstance<py::bool_>(v)) {
      out.set(key, v.cast<bool>());
    } else if (py::isinstance<py::int_>(v)) {
      out.set(key, v.cast<std::int64_t>());
    } else if (py::isinstance<py::float_>(v)) {
      out.set(key, v.cast<double>());
    } else if (py::isinstance<py::str>(v) ||
               py::isinstance(v, py::module_::import("os").attr("PathLike"))) {
      out.set(key, std::string(py::str(py::module_::import("os").attr("fspath")(v))));
    } else if (py::isinstance<py::sequence>(v)) {
      const auto seq = v.cast<py::sequence>();
      bool all_names = seq.size() > 0;
      for (const auto& item : seq) all_names = all_names && py::isinstance<py::str>(item);
      if (all_names) {
        std::string joined;
        for (const auto& item : seq)
          joined += (joined.empty() ? "" : ",") + item.cast<std::string>();
        out.set(key, joined);
      } else {
        std::vector<double> numbers;
        for (const auto& item : seq) {
          if (py::isinstance<py::bool_>(item) || !PyNumber_Check(item.ptr())) {
            raiseError(where + ": expected a list of numbers or of names");
          }
          numbers.push_back(item.cast<double>());
        }
        out.set(key, std::move(numbers));
      }
    } else {
      raiseError(where + ": unsupported value type " +
                 std::string(py::str(py::type::of(v).attr("__name__"))) +
                 " (expected bool, int, float, str or a list)");
    }
  }
  return out;
}

py::dict parametersToDict(const core::ParameterMap& params) {
  py::dict out;
  for (const std::string& key : params.keys()) {
    std::visit([&](const auto& v) { out[py::str(key)] = py::cast(v); }, *params.find(key));
  }
  return out;
}

std::string elementLocation(const core::Element& e) {
  if (!e.location.path.empty() && e.location.line != core::ElementLocation::kUnset) {
    return e.location.path + ":" + std::to_string(e.location.line);
  }
  return e.location.toString();
}

py::object parseJson(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

void bindCore(py::module_& m) {
  // Never destroyed: a static py::object would be released after the
  // interpreter has finalised.
  auto* error = new py::exception<std::runtime_error>(m, "Error", PyExc_RuntimeError);
  g_error_type = error->ptr();
  m.attr("Error").attr("__doc__") =
      "An OmniMapper library error (bad file, config key, option or data); the message names "
      "the file, line or key and what was expected.";

  py::class_<core::Timestamp>(m, "Timestamp",
                              "An exact dataset time: int64 nanoseconds (core::Timestamp).")
      .def(py::init<std::int64_t>(), py::arg("nanoseconds") = 0)
      .def_static("from_seconds", &core::Timestamp::fromSeconds, py::arg("seconds"),
                  "Rounds to the nearest nanosecond.")
      .def_property_readonly("ns", &core::Timestamp::nanoseconds, "nanoseconds")
      .def_property_readonly("seconds", &core::Timestamp::toSeconds, "seconds (float)")
      .def("__float__", &core::Timestamp::toSeconds)
      .def("__int__", &core::Timestamp::nanoseconds)
      .def("__hash__", [](core::Timestamp t) { return std::hash<core::Timestamp>()(t); })
      .def(py::self == py::self)
      .def(py::self != py::self)
      .def(py::self < py::self)
      .def(py::self <= py::self)
      .def(py::self > py::self)
      .def(py::self >= py::self)
      .def("__str__", &core::Timestamp::toString)
      .def("__repr__", [](core::Timestamp t) {
        return "omnimapper.Timestamp(" + std::to_string(t.nanoseconds()) + ")";
      });

  py::class_<core::Key>(m, "Key", "A factor-graph variable: a symbol letter and an index (x3).")
      .def(py::init([](const std::string& chr, std::uint64_t index) {
             if (chr.size() != 1)
               raiseError("Key: the symbol must be one character, got '" + chr + "'");
             if (index > core::Key::kMaxIndex) raiseError("Key: index out of range");
             return core::Key(chr[0], index);
           }),
           py::arg("symbol"), py::arg("index"))
      .def_property_readonly("symbol", [](core::Key k) { return std::string(1, k.chr()); })
      .def_property_readonly("index", &core::Key::index)
      .def("__hash__", [](core::Key k) { return std::hash<core::Key>()(k); })
      .def(py::self == py::self)
      .def(py::self != py::self)
      .def(py::self < py::self)
      .def("__str__", &core::Key::toString)
      .def("__repr__", [](core::Key k) {
        return "omnimapper.Key('" + std::string(1, k.chr()) + "', " + std::to_string(k.index()) +
               ")";
      });
}

}  // namespace omnimapper::python
