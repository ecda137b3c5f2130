#include "omnimapper/plugins/rgbd_image_folder.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "omnimapper/plugins/vocabulary.h"
#include "rgbd_images.h"
#include "text_numbers.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRgbd = "rgbd";

std::string size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// All whitespace-separated numbers of a small text file.
Status readNumbers(const fs::path& path, const std::string& type, std::vector<double>* out) {
  std::ifstream in(path);
  if (!in) return Status::Error(type + ": cannot open '" + path.string() + "'");
  for (std::string token; in >> token;) {
    double v = 0.0;
    if (!detail::parseDouble(token, &v)) {
      return Status::Error(type + ": '" + path.string() + "': '" + token +
                           "' is not a finite number");
    }
    out->push_back(v);
  }
  return Status::Ok();
}

// cv::imread reports problems by returning an empty matrix; some codecs throw.
Result<cv::Mat> readImage(const fs::path& path, const std::string& type, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Status::Error(type + ": " + what + " image '" + path.string() + "' does not exist");
  }
  cv::Mat m;
  try {
    m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return Status::Error(type + ": cannot read " + what + " image '" + path.string() +
                         "': " + e.what());
  }
  if (m.empty()) {
    return Status::Error(type + ": cannot read " + what + " image '" + path.string() +
                         "' (missing, truncated or not a PNG/JPEG OpenCV can decode)");
  }
  return m;
}

}  // namespace

core::Timestamp nominalStamp(std::size_t index, double rate_hz) {
  return core::Timestamp::fromNanoseconds(std::llround(static_cast<double>(index) * 1e9 / rate_hz));
}

Status readCameraMatrixFile(const fs::path& path, core::CameraIntrinsics* k) {
  std::vector<double> v;
  if (Status s = readNumbers(path, "camera matrix", &v); !s) return s;
  if (v.size() != 9 || v[1] != 0.0 || v[3] != 0.0 || v[6] != 0.0 || v[7] != 0.0 || v[8] != 1.0 ||
      !(v[0] > 0.0) || !(v[4] > 0.0)) {
    return Status::Error("'" + path.string() +
                         "': expected a 3x3 camera matrix 'fx 0 cx  0 fy cy  0 0 1' with fx, fy "
                         "> 0 (" +
                         std::to_string(v.size()) + " numbers read)");
  }
  k->fx = v[0];
  k->cx = v[2];
  k->fy = v[4];
  k->cy = v[5];
  return Status::Ok();
}

Result<core::Pose3> parsePoseMatrix(const std::vector<double>& v, const std::string& where) {
  if (v.size() != 16) {
    return Status::Error(where + "expected a 4x4 matrix (16 numbers), found " +
                         std::to_string(v.size()));
  }
  if (std::abs(v[12]) > 1e-6 || std::abs(v[13]) > 1e-6 || std::abs(v[14]) > 1e-6 ||
      std::abs(v[15] - 1.0) > 1e-6) {
    return Status::Error(where + "the last row of the 4x4 pose is not 0 0 0 1");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  // 7-Scenes' rotations are orthonormal to ~1e-4 only; Pose3 renormalises
  // the quaternion. Anything far from a rotation is a corrupt file.
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-2 || R.determinant() < 0.0) {
    return Status::Error(where + "the 3x3 block of the pose is not a rotation");
  }
  return core::Pose3::fromMatrix(m);
}

Result<std::unique_ptr<RgbdImageFolderReader>> RgbdImageFolderReader::create(
    const RgbdFolderOptions& options, std::vector<RgbdFolderFrame> frames) {
  const std::string& type = options.type;
  if (frames.empty()) {
    return Status::Error(type + ": no frames in '" + options.folder.string() + "'");
  }
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (!(frames[i - 1].stamp < frames[i].stamp)) {
      return Status::Error(type + ": frame '" + frames[i].depth +
                           "' is not stamped after the previous one");
    }
  }
  const auto& k = options.intrinsics;
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.cx) || !std::isfinite(k.cy) ||
      k.width == 0 || k.height == 0) {
    return Status::Error(type +
                         ": intrinsics need fx, fy > 0, finite cx, cy and width, height > 0");
  }
  if (!(options.depth_scale > 0.0) || !std::isfinite(options.depth_scale)) {
    return Status::Error(type + ": depth_scale must be > 0");
  }
  std::unique_ptr<RgbdImageFolderReader> r(new RgbdImageFolderReader());
  r->options_ = options;
  r->frames_ = std::move(frames);
  return r;
}

core::TimeRange RgbdImageFolderReader::timeSpan() const {
  return core::TimeRange::between(frames_.front().stamp, frames_.back().stamp);
}

std::optional<core::Trajectory> RgbdImageFolderReader::groundTruth() const {
  std::vector<core::StampedPose3> poses;
  for (const RgbdFolderFrame& f : frames_) {
    if (f.T_world_camera) poses.push_back({f.stamp, *f.T_world_camera});
  }
  if (poses.empty()) return std::nullopt;
  auto t = core::Trajectory::fromPoses(std::move(poses));
  if (!t.ok()) return std::nullopt;  // cannot happen: create() checked the stamps
  return std::move(t).value();
}

core::Element RgbdImageFolderReader::makeElement(std::size_t index) const {
  core::Element e;
  e.id = index;
  e.stamp = frames_[index].stamp;
  e.sensor = kRgbd;
  e.location.path = (options_.folder / frames_[index].depth).string();
  e.location.index = index;
  return e;
}

Result<std::optional<core::Element>> RgbdImageFolderReader::readNext() {
  if (cursor_ >= frames_.size()) return std::optional<core::Element>();
  return std::optional<core::Element>(makeElement(cursor_++));
}

Result<std::optional<core::Element>> RgbdImageFolderReader::readNext(const std::string& sensor) {
  if (sensor != kRgbd) return Status::Error(options_.type + ": unknown sensor '" + sensor + "'");
  if (sensor_cursor_ >= frames_.size()) return std::optional<core::Element>();
  return std::optional<core::Element>(makeElement(sensor_cursor_++));
}

Result<std::shared_ptr<const core::RawData>> RgbdImageFolderReader::loadRaw(
    const core::Element& element) {
  const std::uint64_t i = element.location.index;
  if (element.sensor != kRgbd || i >= frames_.size() || frames_[i].stamp != element.stamp) {
    return Status::Error(options_.type + ": element " + std::to_string(element.id) + " (" +
                         element.sensor + " at " + element.stamp.toString() +
                         " s) is not one of this reader's");
  }
  return loadFrame(frames_[i]);
}

Result<std::shared_ptr<const core::RawData>> RgbdImageFolderReader::loadFrame(
    const RgbdFolderFrame& f) const {
  const std::string& type = options_.type;
  const core::CameraIntrinsics& k = options_.intrinsics;
  const int w = static_cast<int>(k.width), h = static_cast<int>(k.height);
  const fs::path depth_path = options_.folder / f.depth;
  auto depth = readImage(depth_path, type, "depth");
  if (!depth.ok()) return depth.status();
  if (depth->type() != CV_16UC1) {
    return Status::Error(type + ": depth image '" + depth_path.string() +
                         "' is not a 16-bit single-channel PNG (value / depth_scale = metres)");
  }
  if (depth->cols != w || depth->rows != h) {
    return Status::Error(type + ": depth image '" + depth_path.string() + "' is " +
                         size(depth->cols, depth->rows) + "; expected " + size(w, h) +
                         " (the intrinsics' width x height)");
  }
  const fs::path color_path = options_.folder / f.color;
  auto color = readImage(color_path, type, "colour");
  if (!color.ok()) return color.status();
  cv::Mat rgb;
  switch (color->type()) {
    case CV_8UC3:
      cv::cvtColor(*color, rgb, cv::COLOR_BGR2RGB);
      break;
    case CV_8UC4:
      cv::cvtColor(*color, rgb, cv::COLOR_BGRA2RGB);
      break;
    case CV_8UC1:
      cv::cvtColor(*color, rgb, cv::COLOR_GRAY2RGB);
      break;
    default:
      return Status::Error(type + ": colour image '" + color_path.string() +
                           "' is not an 8-bit colour or grey image");
  }
  if (rgb.cols != w || rgb.rows != h) {
    return Status::Error(type + ": colour image '" + color_path.string() + "' is " +
                         size(rgb.cols, rgb.rows) + "; expected " + size(w, h));
  }
  auto frame = std::make_shared<core::RgbdFrame>();
  frame->intrinsics = k;
  frame->color_stamp = f.stamp;
  detail::fillRgbdImages({rgb.ptr<std::uint8_t>(0), rgb.step},
                         {depth->ptr<std::uint8_t>(0), depth->step}, w, h, options_.depth_scale,
                         /*max_is_invalid=*/true, frame.get());
  return std::shared_ptr<const core::RawData>(std::move(frame));
}

Result<RgbdFolderOptions> folderOptions(const std::string& type, const fs::path& folder,
                                        const RgbdFolderParams& params,
                                        const core::CameraIntrinsics& defaults) {
  RgbdFolderOptions o;
  o.type = type;
  o.folder = folder;
  o.depth_scale = params.depth_scale;
  o.intrinsics = defaults;
  std::error_code ec;
  if (params.intrinsics) {
    o.intrinsics = *params.intrinsics;
  } else if (fs::is_regular_file(folder / "camera-intrinsics.txt", ec)) {
    if (Status s = readCameraMatrixFile(folder / "camera-intrinsics.txt", &o.intrinsics); !s) {
      return Status::Error(type + ": " + s.message());
    }
  }
  o.intrinsics.width = params.width;
  o.intrinsics.height = params.height;
  return o;
}

Status readRgbdFolderParams(const core::ParameterMap& p, const std::vector<std::string>& extra_keys,
                            RgbdFolderParams* out) {
  std::vector<std::string> keys = {"path",        "error_policy", "fx",          "fy",
                                   "cx",          "cy",           "width",       "height",
                                   "depth_scale", "rate_hz",      "missing_pose"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  if (Status s = p.checkKnownKeys(keys); !s) return s;
  auto path = p.getString("path");
  if (!path.ok()) return path.status();
  out->folder = *path;
  const char* const names[4] = {"fx", "fy", "cx", "cy"};
  int given = 0;
  for (const char* k : names) given += p.contains(k) ? 1 : 0;
  if (given != 0) {
    core::CameraIntrinsics k;
    double* dst[4] = {&k.fx, &k.fy, &k.cx, &k.cy};
    for (int i = 0; i < 4; ++i) {
      if (!p.contains(names[i])) {
        return Status::Error(p.describeKey(names[i]) +
                             ": missing; explicit intrinsics need all of fx, fy, cx, cy");
      }
      auto v = p.getDouble(names[i]);
      if (!v.ok()) return v.status();
      if (!std::isfinite(*v) || (i < 2 && !(*v > 0.0))) {
        return Status::Error(p.describeKey(names[i]) + ": must be finite" +
                             (i < 2 ? " and > 0" : ""));
      }
      *dst[i] = *v;
    }
    out->intrinsics = k;
  }
  for (auto [key, dst] : {std::pair<const char*, std::uint32_t*>{"width", &out->width},
                          std::pair<const char*, std::uint32_t*>{"height", &out->height}}) {
    auto v = p.getInt(key, *dst);
    if (!v.ok()) return v.status();
    if (*v < 1 || *v > 100000) {
      return Status::Error(p.describeKey(key) + ": " + std::to_string(*v) +
                           " is out of range [1, 100000]");
    }
    *dst = static_cast<std::uint32_t>(*v);
  }
  for (auto [key, dst] : {std::pair<const char*, double*>{"depth_scale", &out->depth_scale},
                          std::pair<const char*, double*>{"rate_hz", &out->rate_hz}}) {
    auto v = p.getDouble(key, *dst);
    if (!v.ok()) return v.status();
    if (!(*v > 0.0) || !std::isfinite(*v)) {
      return Status::Error(p.describeKey(key) + ": must be a finite number > 0");
    }
    *dst = *v;
  }
  auto policy = p.getString("missing_pose", "error");
  if (!policy.ok()) return policy.status();
  if (*policy != "error" && *policy != "skip") {
    return Status::Error(p.describeKey("missing_pose") + ": '" + *policy +
                         "' (expected error or skip)");
  }
  out->skip_missing_pose = *policy == "skip";
  return Status::Ok();
}

}  // namespace omnimapper::plugins
