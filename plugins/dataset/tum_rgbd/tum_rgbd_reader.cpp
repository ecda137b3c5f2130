#include "omnimapper/plugins/tum_rgbd_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "dataset_folder.h"
#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/text_fields.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "reader_params.h"
#include "rgbd_images.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRgbd = "rgbd";
constexpr const char* kAccel = "accelerometer";

std::string where(const std::string& file, std::uint64_t line) {
  return file + ":" + std::to_string(line) + ": ";
}

// One parsed line of a TUM text file: the stamp and the fields after it.
struct TextLine {
  Timestamp stamp;
  std::uint64_t line = 0;
  std::vector<std::string> fields;
};

struct ListCounts {
  std::size_t malformed = 0;
  io::OrderCounts order;
};

// Reads a TUM text file ('#' comments, blank lines, whitespace-separated
// fields, the first a stamp in seconds). `layout` names the fields for the
// messages; with `numeric` the fields after the stamp must be finite numbers.
Status readTextFile(const fs::path& path, const std::vector<std::string>& layout, bool numeric,
                    io::OrderPolicy policy, std::vector<TextLine>* out, ListCounts* counts) {
  const std::string name = path.filename().string();
  auto lines = io::LineSource::open(path);
  if (!lines.ok()) return Status::Error("tum_rgbd: " + lines.error());
  const std::string expected = io::joinNames(layout, " ");
  const Status read = lines->forEach("tum_rgbd: ", [&](const std::string& text) {
    const std::uint64_t line = lines->lineNumber();
    const std::vector<std::string> fields = io::splitBlankFields(text);
    if (fields.empty() || fields[0][0] == '#') return Status::Ok();
    std::string problem;
    TextLine l;
    l.line = line;
    if (fields.size() != layout.size()) {
      problem = "expected " + std::to_string(layout.size()) + " fields (" + expected + "), found " +
                std::to_string(fields.size());
    } else if (auto t = io::parseSecondsExact(fields[0]); !t.ok()) {
      problem = "timestamp '" + fields[0] + "': " + t.error();
    } else {
      l.stamp = *t;
      for (std::size_t k = 1; numeric && k < fields.size() && problem.empty(); ++k) {
        char* end = nullptr;
        const double v = std::strtod(fields[k].c_str(), &end);
        if (end != fields[k].c_str() + fields[k].size() || !std::isfinite(v)) {
          problem = layout[k] + ": '" + fields[k] + "' is not a finite number";
        }
      }
    }
    if (!problem.empty()) {
      if (policy == io::OrderPolicy::kFail) {
        return Status::Error("tum_rgbd: " + where(name, line) + problem);
      }
      ++counts->malformed;
      if (counts->order.first_problem.empty()) {
        counts->order.first_problem = where(name, line) + problem;
      }
      return Status::Ok();
    }
    l.fields.assign(fields.begin() + 1, fields.end());
    out->push_back(std::move(l));
    return Status::Ok();
  });
  if (!read) return read;
  auto w = [&](const TextLine& r) { return where(name, r.line); };
  auto ref = [](const TextLine& r) { return "of line " + std::to_string(r.line); };
  return io::applyOrderPolicy(*out, policy, "tum_rgbd: ", w, ref, &counts->order);
}

std::string describeType(const cv::Mat& m) {
  static const char* const kDepth[] = {"8-bit unsigned", "8-bit signed",   "16-bit unsigned",
                                       "16-bit signed",  "32-bit integer", "32-bit float",
                                       "64-bit float",   "16-bit float"};
  const int d = m.depth();
  return std::string(d >= 0 && d < 8 ? kDepth[d] : "unknown") + " " + std::to_string(m.channels()) +
         "-channel";
}

// cv::imread reports problems by returning an empty matrix; some codecs throw.
Result<cv::Mat> readImage(const fs::path& path, const std::string& what, const std::string& at) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return Status::Error("tum_rgbd: " + at + what + " image '" + path.string() +
                         "' does not exist");
  }
  cv::Mat m;
  try {
    m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return Status::Error("tum_rgbd: " + at + "cannot read " + what + " image '" + path.string() +
                         "': " + e.what());
  }
  if (m.empty()) {
    return Status::Error("tum_rgbd: " + at + "cannot read " + what + " image '" + path.string() +
                         "' (not an image OpenCV can decode)");
  }
  return m;
}

// The intrinsics: explicit, named by `camera`, or told by the folder name.
Result<core::CameraIntrinsics> intrinsicsFor(const TumRgbdOptions& options, bool* builtin) {
  std::error_code ec;
  const fs::path& folder = options.folder;
  if (options.intrinsics) return *options.intrinsics;
  std::optional<TumCamera> camera = options.camera;
  if (!camera) {
    // "rgbd_dataset_freiburg1_xyz/" has an empty filename(); the parent is the folder.
    fs::path name = folder.filename().empty() ? folder.parent_path().filename() : folder.filename();
    if (name == "." || name == ".." || name.empty()) name = fs::absolute(folder, ec).filename();
    camera = tumCameraFromFolderName(name.string());
    if (!camera) {
      return Status::Error("tum_rgbd: cannot tell the camera from the folder name '" +
                           name.string() +
                           "' (no freiburg1/2/3 in it); set camera: freiburg1 | freiburg2 | "
                           "freiburg3, or fx, fy, cx, cy");
    }
  }
  *builtin = true;
  return tumIntrinsics(*camera);
}

// Reads rgb.txt, depth.txt and (when present) accelerometer.txt under the
// order policy; drops are counted in `stats` and logged once per file.
Status readLists(const TumRgbdOptions& options, TumRgbdStats* stats, std::vector<TextLine>* rgb,
                 std::vector<TextLine>* depth, std::vector<TextLine>* accel, bool* has_accel) {
  std::error_code ec;
  const fs::path& folder = options.folder;
  ListCounts counts[3];
  const io::OrderPolicy policy = options.error_policy;
  if (Status s = readTextFile(folder / "rgb.txt", {"timestamp", "filename"}, false, policy, rgb,
                              &counts[0]);
      !s) {
    return s;
  }
  if (Status s = readTextFile(folder / "depth.txt", {"timestamp", "filename"}, false, policy, depth,
                              &counts[1]);
      !s) {
    return s;
  }
  *has_accel = fs::is_regular_file(folder / "accelerometer.txt", ec);
  if (*has_accel) {
    if (Status s = readTextFile(folder / "accelerometer.txt", {"timestamp", "ax", "ay", "az"}, true,
                                policy, accel, &counts[2]);
        !s) {
      return s;
    }
  }
  const char* const names[3] = {"rgb.txt", "depth.txt", "accelerometer.txt"};
  for (int i = 0; i < 3; ++i) {
    const ListCounts& c = counts[i];
    stats->malformed_skipped += c.malformed;
    stats->dropped_unsorted += c.order.dropped_unsorted;
    stats->dropped_duplicates += c.order.dropped_duplicates;
    stats->reordered += c.order.reordered;
    const std::size_t dropped = c.malformed + c.order.dropped_unsorted + c.order.dropped_duplicates;
    if (dropped > 0) {
      detail::logger("plugin.tum_rgbd")
          ->warn(
              "tum_rgbd: {}: dropped {} malformed, {} unsorted and {} duplicate lines (first: {})",
              names[i], c.malformed, c.order.dropped_unsorted, c.order.dropped_duplicates,
              c.order.first_problem);
    }
  }
  return Status::Ok();
}

// (depth, rgb) index pairs, by depth index.
std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<TextLine>& rgb,
                                                           const std::vector<TextLine>& depth,
                                                           double max_time_gap_s) {
  // Association as TUM's associate.py: all pairs closer than the gap, taken
  // greedily by increasing difference. Both lists are sorted, so the
  // candidates of one depth image are a contiguous run of colour images.
  const std::int64_t gap = std::llround(max_time_gap_s * 1e9);
  std::vector<std::tuple<std::int64_t, std::size_t, std::size_t>> candidates;
  std::size_t first = 0;
  for (std::size_t d = 0; d < depth.size(); ++d) {
    const std::int64_t td = depth[d].stamp.nanoseconds();
    while (first < rgb.size() && rgb[first].stamp.nanoseconds() <= td - gap) ++first;
    for (std::size_t r = first; r < rgb.size() && rgb[r].stamp.nanoseconds() < td + gap; ++r) {
      candidates.emplace_back(std::llabs(rgb[r].stamp.nanoseconds() - td), d, r);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> rgb_used(rgb.size(), 0), depth_used(depth.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  for (const auto& [diff, d, r] : candidates) {
    if (rgb_used[r] || depth_used[d]) continue;
    rgb_used[r] = depth_used[d] = 1;
    matches.emplace_back(d, r);
  }
  std::sort(matches.begin(), matches.end());  // by depth index = depth stamp
  return matches;
}

}  // namespace

namespace {
constexpr core::EnumName<TumCamera> kTumCameraNames[] = {
    {TumCamera::kFreiburg1, "freiburg1"}, {TumCamera::kFreiburg2, "freiburg2"},
    {TumCamera::kFreiburg3, "freiburg3"}, {TumCamera::kFreiburg1, "fr1"},
    {TumCamera::kFreiburg2, "fr2"},       {TumCamera::kFreiburg3, "fr3"}};
}  // namespace

Result<TumCamera> parseTumCamera(const std::string& name) {
  return core::parseEnum(kTumCameraNames, name, "TUM camera");
}

const char* tumCameraName(TumCamera camera) { return core::enumName(kTumCameraNames, camera); }

core::CameraIntrinsics tumIntrinsics(TumCamera camera) {
  // The "calibrated" values TUM publishes for the registered depth images
  // (file_formats page, "Intrinsic Camera Calibration of the Kinect").
  core::CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  switch (camera) {
    case TumCamera::kFreiburg1:
      k.fx = 517.3, k.fy = 516.5, k.cx = 318.6, k.cy = 255.3;
      break;
    case TumCamera::kFreiburg2:
      k.fx = 520.9, k.fy = 521.0, k.cx = 325.1, k.cy = 249.7;
      break;
    case TumCamera::kFreiburg3:
      k.fx = 535.4, k.fy = 539.2, k.cx = 320.1, k.cy = 247.6;
      break;
  }
  return k;
}

std::optional<TumCamera> tumCameraFromFolderName(const std::string& folder_name) {
  for (TumCamera c : {TumCamera::kFreiburg1, TumCamera::kFreiburg2, TumCamera::kFreiburg3}) {
    if (folder_name.find(tumCameraName(c)) != std::string::npos) return c;
  }
  return std::nullopt;
}

Status TumRgbdOptions::validate() const {
  if (folder.empty()) return Status::Error("tum_rgbd: no dataset folder given (path)");
  if (!(max_time_gap > 0.0) || !std::isfinite(max_time_gap)) {
    return Status::Error("tum_rgbd: max_time_gap must be > 0 s, got " +
                         std::to_string(max_time_gap));
  }
  if (!(depth_factor > 0.0) || !std::isfinite(depth_factor)) {
    return Status::Error("tum_rgbd: depth_factor must be > 0, got " + std::to_string(depth_factor));
  }
  if (cloud_stride < 1) return Status::Error("tum_rgbd: cloud_stride must be >= 1");
  if (intrinsics) {
    const auto& k = *intrinsics;
    if (!(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.cx) || !std::isfinite(k.cy)) {
      return Status::Error("tum_rgbd: intrinsics need fx > 0, fy > 0 and finite cx, cy");
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<TumRgbdReader>> TumRgbdReader::open(const TumRgbdOptions& options) {
  if (Status s = options.validate(); !s) return s;
  std::error_code ec;
  const fs::path& folder = options.folder;
  if (Status s = detail::checkDatasetFolder("tum_rgbd", "dataset", folder); !s) return s;
  for (const char* list : {"rgb.txt", "depth.txt"}) {
    if (!fs::is_regular_file(folder / list, ec)) {
      return Status::Error("tum_rgbd: no " + std::string(list) + " in '" + folder.string() +
                           "' (expected a TUM RGB-D sequence folder: rgb.txt, depth.txt, rgb/, "
                           "depth/)");
    }
  }

  std::unique_ptr<TumRgbdReader> reader(new TumRgbdReader());
  reader->options_ = options;
  auto intrinsics = intrinsicsFor(options, &reader->builtin_intrinsics_);
  if (!intrinsics.ok()) return intrinsics.status();
  reader->intrinsics_ = *intrinsics;
  std::vector<TextLine> rgb, depth, accel;
  if (Status s = readLists(options, &reader->stats_, &rgb, &depth, &accel, &reader->has_accel_);
      !s) {
    return s;
  }
  if (fs::is_regular_file(folder / "groundtruth.txt", ec)) {
    reader->ground_truth_ = folder / "groundtruth.txt";
  }
  const auto matches = associate(rgb, depth, options.max_time_gap);
  for (const auto& [d, r] : matches) {
    Pair p;
    p.rgb = {rgb[r].stamp, rgb[r].fields[0], rgb[r].line};
    p.depth = {depth[d].stamp, depth[d].fields[0], depth[d].line};
    reader->pairs_.push_back(std::move(p));
  }
  reader->stats_.pairs = matches.size();
  reader->stats_.unmatched_rgb = rgb.size() - matches.size();
  reader->stats_.unmatched_depth = depth.size() - matches.size();
  if (matches.empty() && (!rgb.empty() || !depth.empty())) {
    detail::logger("plugin.tum_rgbd")
        ->warn("tum_rgbd: no colour/depth pair closer than max_time_gap = {} s in '{}'",
               options.max_time_gap, folder.string());
  }
  for (const TextLine& l : accel) {
    AccelSample a;
    a.stamp = l.stamp;
    a.line = l.line;
    for (int k = 0; k < 3; ++k) a.a[k] = std::strtof(l.fields[k].c_str(), nullptr);
    reader->accel_.push_back(a);
  }
  reader->stats_.accelerometer = reader->accel_.size();

  // Merge: by stamp; the accelerometer (sensor 0) first at equal stamps.
  std::vector<std::vector<Timestamp>> stamps(2);
  for (const AccelSample& a : reader->accel_) stamps[0].push_back(a.stamp);
  for (const Pair& p : reader->pairs_) stamps[1].push_back(p.depth.stamp);
  reader->setStreamIndex(core::StreamIndex::merge({kAccel, kRgbd}, stamps));
  return reader;
}

std::vector<std::string> TumRgbdReader::sensors() const {
  if (has_accel_) return {kAccel, kRgbd};
  return {kRgbd};
}

core::Element TumRgbdReader::indexedElement(const core::StreamIndex::Entry& entry) const {
  core::Element e;
  e.location.index = entry.record;
  if (entry.sensor == 0) {
    e.location.path = (options_.folder / "accelerometer.txt").string();
    e.location.line = accel_[entry.record].line;
  } else {
    const Pair& p = pairs_[entry.record];
    e.location.path = (options_.folder / p.depth.file).string();
    e.location.line = p.depth.line;
  }
  return e;
}

Result<std::shared_ptr<const core::RawData>> TumRgbdReader::loadRaw(const core::Element& element) {
  const std::uint64_t i = element.location.index;
  if (element.sensor == kAccel && i < accel_.size() && accel_[i].stamp == element.stamp) {
    auto imu = std::make_shared<core::ImuSample>();
    const AccelSample& a = accel_[i];
    imu->linear_acceleration = Eigen::Vector3d(a.a[0], a.a[1], a.a[2]);
    return std::shared_ptr<const core::RawData>(std::move(imu));
  }
  if (element.sensor == kRgbd && i < pairs_.size() && pairs_[i].depth.stamp == element.stamp) {
    return loadFrame(pairs_[i]);
  }
  return Status::Error("tum_rgbd: element " + std::to_string(element.id) + " (" + element.sensor +
                       " at " + element.stamp.toString() + " s) is not one of this reader's");
}

namespace {

// The colour image as 8-bit RGB (OpenCV decodes to BGR, BGRA or grey); false for any
// other pixel type.
bool toRgb8(const cv::Mat& color, cv::Mat* rgb) {
  switch (color.type()) {
    case CV_8UC3:
      cv::cvtColor(color, *rgb, cv::COLOR_BGR2RGB);
      return true;
    case CV_8UC4:
      cv::cvtColor(color, *rgb, cv::COLOR_BGRA2RGB);
      return true;
    case CV_8UC1:
      cv::cvtColor(color, *rgb, cv::COLOR_GRAY2RGB);
      return true;
    default:
      return false;
  }
}

// Pinhole back-projection of pixel (u, v) at depth z:
// x = (u - cx) z / fx, y = (v - cy) z / fy (TUM's generate_pointcloud.py), every
// stride-th pixel; pixels without depth stay as NaN points (the cloud is organised).
core::PointCloud backProject(const core::RgbdFrame& frame, std::uint32_t stride) {
  const core::CameraIntrinsics& k = frame.intrinsics;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  core::PointCloud cloud;
  cloud.width = (k.width + stride - 1) / stride;
  cloud.height = (k.height + stride - 1) / stride;
  cloud.points.reserve(static_cast<std::size_t>(cloud.width) * cloud.height);
  cloud.rgb.reserve(cloud.points.capacity());
  for (std::uint32_t v = 0; v < k.height; v += stride) {
    for (std::uint32_t u = 0; u < k.width; u += stride) {
      const std::size_t px = static_cast<std::size_t>(v) * k.width + u;
      const float z = frame.depth.depth[px];
      if (std::isnan(z)) {
        cloud.points.emplace_back(nan, nan, nan);
      } else {
        cloud.points.emplace_back(static_cast<float>((u - k.cx) * z / k.fx),
                                  static_cast<float>((v - k.cy) * z / k.fy), z);
      }
      const std::uint8_t* c = &frame.color.bytes[3 * px];
      cloud.rgb.push_back((std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | c[2]);
    }
  }
  return cloud;
}

}  // namespace

Result<std::shared_ptr<const core::RawData>> TumRgbdReader::loadFrame(const Pair& pair) const {
  const std::string depth_at = where("depth.txt", pair.depth.line);
  const std::string rgb_at = where("rgb.txt", pair.rgb.line);
  auto depth = readImage(options_.folder / pair.depth.file, "depth", depth_at);
  if (!depth.ok()) return depth.status();
  if (depth->type() != CV_16UC1) {
    return Status::Error("tum_rgbd: " + depth_at + "depth image '" + pair.depth.file + "' is " +
                         describeType(*depth) +
                         "; expected a 16-bit single-channel PNG (value / depth_factor = metres)");
  }
  auto color = readImage(options_.folder / pair.rgb.file, "colour", rgb_at);
  if (!color.ok()) return color.status();
  cv::Mat rgb;
  if (!toRgb8(*color, &rgb)) {
    return Status::Error("tum_rgbd: " + rgb_at + "colour image '" + pair.rgb.file + "' is " +
                         describeType(*color) + "; expected an 8-bit colour (or grey) PNG");
  }
  const int w = depth->cols, h = depth->rows;
  if (rgb.cols != w || rgb.rows != h) {
    return Status::Error("tum_rgbd: " + rgb_at + "colour image '" + pair.rgb.file + "' is " +
                         std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                         " but its depth image '" + pair.depth.file + "' is " + std::to_string(w) +
                         "x" + std::to_string(h));
  }
  core::CameraIntrinsics k = intrinsics_;
  if (builtin_intrinsics_ &&
      (k.width != static_cast<std::uint32_t>(w) || k.height != static_cast<std::uint32_t>(h))) {
    return Status::Error("tum_rgbd: " + depth_at + "depth image '" + pair.depth.file + "' is " +
                         std::to_string(w) + "x" + std::to_string(h) +
                         " but the built-in TUM intrinsics are for 640x480; give fx, fy, cx, cy");
  }
  k.width = static_cast<std::uint32_t>(w);
  k.height = static_cast<std::uint32_t>(h);

  auto frame = std::make_shared<core::RgbdFrame>();
  frame->intrinsics = k;
  frame->color_stamp = pair.rgb.stamp;
  detail::fillRgbdImages({rgb.ptr<std::uint8_t>(0), rgb.step},
                         {depth->ptr<std::uint8_t>(0), depth->step}, depth->cols, depth->rows,
                         options_.depth_factor, /*max_is_invalid=*/false, frame.get());
  if (options_.cloud) frame->cloud = backProject(*frame, options_.cloud_stride);
  return std::shared_ptr<const core::RawData>(std::move(frame));
}

namespace {

// The reader's parameters (docs/plugins/tum_rgbd.md).
Result<TumRgbdOptions> tumRgbdOptionsFrom(const core::ParameterMap& p) {
  TumRgbdOptions o;
  if (Status s = detail::readDatasetParams(p,
                                           {"max_time_gap", "camera", "fx", "fy", "cx", "cy",
                                            "depth_factor", "cloud", "cloud_stride"},
                                           &o.folder, &o.error_policy);
      !s)
    return s;
  detail::ParamReader r(p);
  r.real("max_time_gap", &o.max_time_gap, 0.0, 1e6, false);
  r.real("depth_factor", &o.depth_factor, 0.0, 1e9, false);
  r.flag("cloud", &o.cloud);
  if (!r.ok()) return r.status();
  auto stride = p.getInt("cloud_stride", 1);
  if (!stride.ok()) return stride.status();
  if (*stride < 1 || *stride > 1000) {
    return Status::Error(p.describeKey("cloud_stride") + ": " + std::to_string(*stride) +
                         " is out of range [1, 1000]");
  }
  o.cloud_stride = static_cast<std::uint32_t>(*stride);
  auto camera = p.getString("camera", "auto");
  if (!camera.ok()) return camera.status();
  if (*camera != "auto") {
    auto c = parseTumCamera(*camera);
    if (!c.ok()) return Status::Error(p.describeKey("camera") + ": " + c.error() + " or auto");
    o.camera = *c;
  }
  const char* const keys[4] = {"fx", "fy", "cx", "cy"};
  int given = 0;
  for (const char* k : keys) given += p.contains(k) ? 1 : 0;
  if (given != 0 && given != 4) {
    for (const char* k : keys) {
      if (!p.contains(k)) {
        return Status::Error(p.describeKey(k) +
                             ": missing; explicit intrinsics need all of fx, fy, cx, cy");
      }
    }
  }
  if (given == 4) {
    if (p.contains("camera") && *camera != "auto") {
      return Status::Error(p.describeKey("camera") +
                           ": give either camera or fx, fy, cx, cy, not both");
    }
    core::CameraIntrinsics k;
    double* dst[4] = {&k.fx, &k.fy, &k.cx, &k.cy};
    for (int i = 0; i < 4; ++i) {
      auto v = p.getDouble(keys[i]);
      if (!v.ok()) return v.status();
      *dst[i] = *v;
    }
    o.intrinsics = k;
  }
  return o;
}

}  // namespace

Status registerTumRgbdReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "tum_rgbd", detail::readerFactory(&tumRgbdOptionsFrom, &TumRgbdReader::open));
}

}  // namespace omnimapper::plugins
