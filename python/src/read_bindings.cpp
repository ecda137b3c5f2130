// omnimapper.read(): a dataset reader of the stock registry as a Python
// iterator over core::Element, and the Element type with its raw data as
// NumPy arrays.
//
// Raw payloads are immutable and shared (core/data/element.h), so the arrays
// are read-only views into them: each array's base object keeps the payload's
// shared_ptr alive, and nothing is copied (a 640 x 480 depth image costs no
// allocation). Values that are computed (laser beam angles, the valid mask)
// are fresh arrays.
#include <pybind11/stl.h>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/plugins/builtin_plugins.h"

namespace omnimapper::python {

namespace {

using core::RawData;

// A capsule owning a copy of the payload's shared_ptr: the base of a view.
py::capsule keepAlive(const std::shared_ptr<const RawData>& raw) {
  return py::capsule(new std::shared_ptr<const RawData>(raw),
                     [](void* p) { delete static_cast<std::shared_ptr<const RawData>*>(p); });
}

// A read-only view of `count` x `shape[1..]` values of T at `data`.
template <typename T>
py::array view(const std::vector<py::ssize_t>& shape, const T* data,
               const std::shared_ptr<const RawData>& owner) {
  // An empty payload has no buffer; NumPy still wants a pointer for a view.
  static const T kEmpty{};
  py::array a(py::dtype::of<T>(), shape, data != nullptr ? data : &kEmpty, keepAlive(owner));
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::object optionalArray(const std::optional<Eigen::Vector3d>& v) {
  if (!v) return py::none();
  return py::array_t<double>(3, v->data());
}

py::object poseArray(const std::optional<core::Pose2>& p) {
  if (!p) return py::none();
  const double xyt[3] = {p->translation().x(), p->translation().y(), p->theta()};
  return py::array_t<double>(3, xyt);
}

py::array imageArray(const core::Image& image, const std::shared_ptr<const RawData>& owner) {
  const auto h = static_cast<py::ssize_t>(image.height);
  const auto w = static_cast<py::ssize_t>(image.width);
  switch (image.format) {
    case core::Image::Format::kRgb8:
      return view<std::uint8_t>({h, w, 3}, image.bytes.data(), owner);
    case core::Image::Format::kGray8:
      return view<std::uint8_t>({h, w}, image.bytes.data(), owner);
    case core::Image::Format::kDepth32f:
      return view<float>({h, w}, image.depth.data(), owner);
  }
  return py::array();
}

py::dict cloudDict(const core::PointCloud& cloud, const std::shared_ptr<const RawData>& owner) {
  const auto n = static_cast<py::ssize_t>(cloud.size());
  py::dict d;
  // Eigen::Vector3f is three packed floats (no alignment padding), so the
  // point vector is an N x 3 float32 block.
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  d["points"] = view<float>({n, 3}, cloud.points.empty() ? nullptr : cloud.points[0].data(), owner);
  d["intensity"] = cloud.hasIntensity()
                       ? py::object(view<float>({n}, cloud.intensity.data(), owner))
                       : py::object(py::none());
  d["rgb"] = cloud.hasColor() ? py::object(view<std::uint32_t>({n}, cloud.rgb.data(), owner))
                              : py::object(py::none());
  d["width"] = cloud.width;
  d["height"] = cloud.height;
  return d;
}

}  // namespace

/// The kind of an element's raw data: "laser_scan", "point_cloud", "image",
/// "rgbd", "imu", "numeric", "other" (a payload type the module does not
/// convert) or "none" (not loaded).
std::string rawKind(const core::Element& e) {
  if (!e.raw) return "none";
  if (e.rawAs<core::LaserScan>()) return "laser_scan";
  if (e.rawAs<core::PointCloud>()) return "point_cloud";
  if (e.rawAs<core::Image>()) return "image";
  if (e.rawAs<core::RgbdFrame>()) return "rgbd";
  if (e.rawAs<core::ImuSample>()) return "imu";
  if (e.rawAs<io::NumericRecord>()) return "numeric";
  return "other";
}

/// The raw data of `e` as Python values (docs/python.md, "Elements").
py::object rawData(const core::Element& e) {
  const std::shared_ptr<const RawData>& raw = e.raw;
  if (!raw) return py::none();
  if (const auto s = e.rawAs<core::LaserScan>()) {
    const auto n = static_cast<py::ssize_t>(s->ranges.size());
    py::array_t<double> angles(n);
    py::array_t<bool> valid(n);
    for (py::ssize_t i = 0; i < n; ++i) {
      angles.mutable_at(i) = s->angle(static_cast<std::size_t>(i));
      valid.mutable_at(i) = s->valid(static_cast<std::size_t>(i));
    }
    py::dict d;
    d["ranges"] = view<float>({n}, s->ranges.data(), raw);
    d["angles"] = angles;
    d["valid"] = valid;
    d["min_range"] = s->min_range;
    d["max_range"] = s->max_range;
    d["odometry_pose"] = poseArray(s->odometry_pose);
    d["laser_pose"] = poseArray(s->laser_pose);
    return std::move(d);
  }
  if (const auto c = e.rawAs<core::PointCloud>()) return cloudDict(*c, raw);
  if (const auto im = e.rawAs<core::Image>()) return imageArray(*im, raw);
  if (const auto f = e.rawAs<core::RgbdFrame>()) {
    py::dict d;
    d["color"] =
        f->color.width > 0 ? py::object(imageArray(f->color, raw)) : py::object(py::none());
    d["depth"] = imageArray(f->depth, raw);
    py::dict k;
    k["fx"] = f->intrinsics.fx;
    k["fy"] = f->intrinsics.fy;
    k["cx"] = f->intrinsics.cx;
    k["cy"] = f->intrinsics.cy;
    k["width"] = f->intrinsics.width;
    k["height"] = f->intrinsics.height;
    d["intrinsics"] = k;
    d["color_stamp"] = f->color_stamp;
    d["cloud"] = f->cloud ? py::object(cloudDict(*f->cloud, raw)) : py::object(py::none());
    return std::move(d);
  }
  if (const auto imu = e.rawAs<core::ImuSample>()) {
    py::dict d;
    d["angular_velocity"] = optionalArray(imu->angular_velocity);
    d["linear_acceleration"] = optionalArray(imu->linear_acceleration);
    d["orientation_xyzw"] = imu->orientation_xyzw
                                ? py::object(py::array_t<double>(4, imu->orientation_xyzw->data()))
                                : py::object(py::none());
    return std::move(d);
  }
  if (const auto rec = e.rawAs<io::NumericRecord>()) {
    py::dict d;
    for (std::size_t i = 0; i < rec->columns().size(); ++i) {
      d[py::str(rec->columns()[i])] = rec->values()[i];
    }
    return std::move(d);
  }
  return py::none();
}

namespace {

// A reader and what iterating it needs.
class PyReader {
 public:
  explicit PyReader(std::unique_ptr<core::DatasetReader> reader) : reader_(std::move(reader)) {}

  core::Element next() {
    auto e = reader_->next();
    if (!e.ok()) raiseError(e.error());
    if (!e->has_value()) throw py::stop_iteration();
    return std::move(**e);
  }
  py::object nextOf(const std::string& sensor) {
    auto e = reader_->next(sensor);
    if (!e.ok()) raiseError(e.error());
    if (!e->has_value()) return py::none();
    return py::cast(std::move(**e));
  }
  core::Element load(core::Element element) {
    check(reader_->load(element));
    return element;
  }
  core::DatasetReader& reader() { return *reader_; }

 private:
  std::unique_ptr<core::DatasetReader> reader_;
};

core::PluginRegistry stockRegistry() {
  core::PluginRegistry registry;
  check(plugins::registerBuiltinPlugins(registry));
  return registry;
}

PyReader openReader(const std::string& type, const py::object& path, const py::object& start,
                    const py::object& end, bool lazy, const std::string& error_policy,
                    const py::kwargs& params) {
  core::ParameterMap p = dictToParameters(params, "read(" + type + ")");
  if (!path.is_none())
    p.set("path", std::string(py::str(py::module_::import("os").attr("fspath")(path))));
  const io::OrderPolicy policy = valueOr(io::parseOrderPolicy(error_policy));
  p.set("error_policy", std::string(io::orderPolicyName(policy)));
  const core::PluginRegistry registry = stockRegistry();
  auto reader = valueOr(registry.createDatasetReader(type, "dataset", p));
  core::ReaderOptions options;
  options.load_raw = !lazy;
  if (!start.is_none() || !end.is_none()) {
    options.mode = core::ReadMode::kTimeWindow;
    options.start = start.is_none() ? core::Timestamp(std::numeric_limits<std::int64_t>::min())
                                    : toTimestamp(start);
    options.end = end.is_none() ? core::Timestamp(std::numeric_limits<std::int64_t>::max())
                                : toTimestamp(end);
  }
  check(reader->setOptions(options));
  return PyReader(std::move(reader));
}

}  // namespace

void bindRead(py::module_& m) {
  py::class_<core::Element>(m, "Element",
                            "One measurement of a dataset: stamp, sensor, location and raw data.")
      .def_readonly("id", &core::Element::id, "number in reading order, from 0")
      .def_readonly("stamp", &core::Element::stamp, "acquisition time (omnimapper.Timestamp)")
      .def_readonly("sensor", &core::Element::sensor, "sensor id, e.g. 'odometry'")
      .def_property_readonly("location", &elementLocation,
                             "where the data lives in the dataset ('file:line', 'file#index')")
      .def_property_readonly("kind", &rawKind,
                             "laser_scan, point_cloud, image, rgbd, imu, numeric, other or none")
      .def_property_readonly("data", &rawData,
                             "the raw data as NumPy arrays / dicts (read-only views); None when "
                             "not loaded")
      .def_property_readonly("has_raw", &core::Element::hasRaw)
      .def("__repr__", [](const core::Element& e) {
        return "<omnimapper.Element " + std::to_string(e.id) + " " + e.sensor + " @ " +
               e.stamp.toString() + " s (" + rawKind(e) + ")>";
      });

  py::class_<PyReader>(m, "Reader", "A dataset reader; iterate it for its elements in time order.")
      .def("__iter__", [](PyReader& r) -> PyReader& { return r; })
      .def("__next__", &PyReader::next)
      .def("next", &PyReader::nextOf, py::arg("sensor"),
           "The next element of one sensor (its own cursor), or None at the end.")
      .def("load", &PyReader::load, py::arg("element"),
           "The element with its raw data read (lazy readers).")
      .def_property_readonly("sensors", [](PyReader& r) { return r.reader().sensors(); })
      .def_property_readonly(
          "extent",
          [](PyReader& r) -> py::object {
            const auto x = r.reader().extent();
            if (!x) return py::none();
            py::dict d;
            d["elements"] = x->elements;
            d["start"] = x->span.start;
            d["end"] = x->span.end;
            return std::move(d);
          },
          "{'elements', 'start', 'end'} of the whole dataset, or None when the reader does not "
          "know it before reading")
      .def_property_readonly("ground_truth_path",
                             [](PyReader& r) -> py::object {
                               const auto p = r.reader().groundTruthPath();
                               return p ? py::object(py::str(p->string())) : py::object(py::none());
                             })
      .def(
          "ground_truth",
          [](PyReader& r) -> py::object {
            const auto t = r.reader().groundTruth();
            return t ? py::object(trajectoryToArray(*t)) : py::object(py::none());
          },
          "The reference trajectory the reader knows (N x 8), or None.")
      .def_property_readonly(
          "extrinsics",
          [](PyReader& r) {
            py::dict d;
            for (const auto& [sensor, pose] : r.reader().sensorExtrinsics()) {
              d[py::str(sensor)] = matrixToArray(pose.matrix());
            }
            return d;
          },
          "T_base_sensor (4 x 4) of the sensors the dataset calibrates");

  m.def("read", &openReader, py::arg("dataset_type"), py::arg("path") = py::none(), py::kw_only(),
        py::arg("start") = py::none(), py::arg("end") = py::none(), py::arg("lazy") = false,
        py::arg("error_policy") = "fail",
        "Opens a dataset with a reader of the stock registry (the config's dataset.type) and "
        "returns an iterator over its elements. start/end (seconds or Timestamp) select a time "
        "window; lazy leaves raw data for Reader.load(); other keyword arguments are the reader's "
        "parameters (dataset.params).");

  m.def(
      "plugin_types",
      [] {
        const core::PluginRegistry r = stockRegistry();
        py::dict d;
        d["measurement"] = r.measurementPluginTypes();
        d["pose"] = r.posePluginTypes();
        d["output"] = r.outputPluginTypes();
        d["dataset"] = r.datasetReaderTypes();
        return d;
      },
      "The type names of the stock registry by kind.");
}

}  // namespace omnimapper::python
