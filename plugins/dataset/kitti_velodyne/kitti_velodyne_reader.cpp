#include "omnimapper/plugins/kitti_velodyne_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "dataset_folder.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "omnimapper/registration/cloud_io.h"
#include "plugin_params.h"
#include "reader_params.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

const std::string kName = "kitti_velodyne: ";

// KITTI's frame number from a file stem made of digits ("000080" -> 80).
std::optional<long> frameOf(const std::string& stem) {
  if (stem.empty() || stem.size() > 12 ||
      !std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return std::nullopt;
  }
  return std::stol(stem);
}

// calib.txt's "Tr:" line (T_cam0_velo, 3x4 row-major). nullopt when the file
// has no Tr line; an error for a malformed one.
Result<std::optional<core::Pose3>> readCalibTr(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return Status::Error(kName + path.string() + ": cannot open");
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.rfind("Tr:", 0) != 0) continue;
    std::istringstream fields(line.substr(3));
    Eigen::Matrix<double, 3, 4> m;
    int count = 0;
    double v;
    while (count < 13 && fields >> v) {
      if (count < 12) m(count / 4, count % 4) = v;
      ++count;
    }
    const std::string where = kName + path.filename().string() + ":" + std::to_string(n) + ": ";
    if (count != 12 || !fields.eof()) {
      return Status::Error(where + "Tr expects 12 numbers (3x4 row-major T_cam0_velo)");
    }
    const Eigen::Matrix3d R = m.leftCols<3>();
    if (!m.allFinite() || (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
        R.determinant() < 0.0) {
      return Status::Error(where + "Tr's 3x3 block is not a rotation");
    }
    return std::optional<core::Pose3>(core::Pose3(R, Eigen::Vector3d(m.col(3))));
  }
  return std::optional<core::Pose3>();
}

Result<std::vector<Timestamp>> readTimes(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return Status::Error(kName + path.string() + ": cannot open");
  std::vector<Timestamp> out;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const std::string text = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
    auto t = io::parseSecondsExact(text);
    if (!t.ok()) {
      return Status::Error(kName + path.filename().string() + ":" + std::to_string(n) +
                           ": expected a time in seconds, found '" + text + "'");
    }
    out.push_back(*t);
  }
  return out;
}

}  // namespace

Status KittiVelodyneOptions::validate() const {
  if (folder.empty()) return Status::Error(std::string(kName) + "no dataset folder given (path)");
  if (sensor.empty()) return Status::Error(std::string(kName) + "sensor must not be empty");
  return Status::Ok();
}

Result<std::unique_ptr<KittiVelodyneReader>> KittiVelodyneReader::open(
    const KittiVelodyneOptions& options) {
  if (Status s = options.validate(); !s) return s;
  const fs::path& folder = options.folder;
  if (Status s = detail::checkDatasetFolder("kitti_velodyne", "dataset", folder); !s) return s;
  std::unique_ptr<KittiVelodyneReader> r(new KittiVelodyneReader());
  r->options_ = options;
  if (Status s = r->listScans(folder); !s) return s;
  const fs::path calib = folder / "calib.txt";
  if (Status s = r->readCalibration(calib); !s) return s;
  if (Status s = r->assignStamps(folder / "times.txt"); !s) return s;
  if (Status s = r->loadGroundTruth(folder, calib); !s) return s;
  return r;
}

// velodyne/*.bin (or the folder's own .bin files) in name order, each checked
// by size; the frame number is the file name's when every name is a number,
// else the index.
Status KittiVelodyneReader::listScans(const fs::path& folder) {
  std::error_code ec;
  const fs::path scans = fs::is_directory(folder / "velodyne", ec) ? folder / "velodyne" : folder;
  for (const auto& entry : fs::directory_iterator(scans, ec)) {
    if (entry.path().extension() == ".bin" && entry.is_regular_file(ec)) {
      files_.push_back({entry.path(), 0, Timestamp()});
    }
  }
  if (ec) return Status::Error(kName + ("cannot list '" + scans.string()) + "': " + ec.message());
  if (files_.empty()) {
    return Status::Error(kName + ("no .bin files in '" + scans.string()) +
                         "' (expected velodyne/*.bin or the .bin files)");
  }
  std::sort(files_.begin(), files_.end(), [](const File& a, const File& b) {
    return a.path.filename().string() < b.path.filename().string();
  });
  bool numbered = true;
  for (std::size_t i = 0; i < files_.size(); ++i) {
    File& f = files_[i];
    // The size alone tells a broken scan; the points are read on load().
    const std::uintmax_t bytes = fs::file_size(f.path, ec);
    if (ec || bytes % 16 != 0) {
      return Status::Error(kName + f.path.string() + ": " +
                           (ec ? "cannot get the file size"
                               : std::to_string(bytes) + " bytes is not a multiple of 16 (float32 "
                                                         "x, y, z, reflectance per point)"));
    }
    const auto frame = frameOf(f.path.stem().string());
    numbered = numbered && frame.has_value();
    f.frame = frame ? *frame : static_cast<long>(i);
  }
  if (!numbered) {
    for (std::size_t i = 0; i < files_.size(); ++i) files_[i].frame = static_cast<long>(i);
  }
  return Status::Ok();
}

// Tr of calib.txt, when there is one.
Status KittiVelodyneReader::readCalibration(const fs::path& calib) {
  std::error_code ec;
  if (!fs::is_regular_file(calib, ec)) return Status::Ok();
  auto tr = readCalibTr(calib);
  if (!tr.ok()) return tr.status();
  if (*tr) {
    T_cam0_velo_ = **tr;
    has_calib_ = true;
  }
  return Status::Ok();
}

// times.txt holds one line per file or one per frame; without it the stamps are
// frame * 0.1 s. They must increase.
Status KittiVelodyneReader::assignStamps(const fs::path& times_path) {
  std::error_code ec;
  const std::size_t n = files_.size();
  if (fs::is_regular_file(times_path, ec)) {
    auto times = readTimes(times_path);
    if (!times.ok()) return times.status();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t line = times->size() == n ? i : static_cast<std::size_t>(files_[i].frame);
      if (line >= times->size()) {
        return Status::Error(kName + times_path.string() + " has " + std::to_string(times->size()) +
                             " lines, but " + files_[i].path.filename().string() + " needs line " +
                             std::to_string(line + 1) + " (one line per file, or per frame)");
      }
      files_[i].stamp = (*times)[line];
    }
  } else {
    for (File& f : files_) f.stamp = Timestamp(static_cast<std::int64_t>(f.frame) * 100000000LL);
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (!(files_[i - 1].stamp < files_[i].stamp)) {
      return Status::Error(kName + files_[i].path.filename().string() + ": stamp " +
                           files_[i].stamp.toString() + " s is not after " +
                           files_[i - 1].path.filename().string() + "'s " +
                           files_[i - 1].stamp.toString() + " s");
    }
  }
  return Status::Ok();
}

// Ground truth: KITTI lines are T_cam0ref_cam0_i; the Velodyne trajectory
// in the first Velodyne frame is Tr^-1 * GT_i * Tr (KITTI odometry devkit,
// readme: "Tr transforms a point from velodyne coordinates into the left
// rectified camera coordinate system"). Written as TUM for the evaluation.
Status KittiVelodyneReader::loadGroundTruth(const fs::path& folder, const fs::path& calib) {
  if (options_.ground_truth.empty()) return Status::Ok();
  std::error_code ec;
  const std::size_t n = files_.size();
  const fs::path gt =
      options_.ground_truth.is_absolute() ? options_.ground_truth : folder / options_.ground_truth;
  io::TrajectoryReadOptions ro;
  ro.format = io::TrajectoryFormat::kKitti;
  ro.kitti_index_period_s = 1.0;  // stamp = line index: only the order matters here
  auto poses = io::readTrajectory(gt, ro);
  if (!poses.ok()) return Status::Error(kName + poses.error());
  const long first = options_.first_frame >= 0 ? options_.first_frame : files_.front().frame;
  if (first < 0 || static_cast<std::size_t>(first) + n > poses->size()) {
    return Status::Error(kName + gt.string() + " has " + std::to_string(poses->size()) +
                         " poses; first_frame " + std::to_string(first) + " and " +
                         std::to_string(n) + " scans need " + std::to_string(first + n));
  }
  if (!has_calib_) {
    detail::logger("plugin.kitti_velodyne")
        ->warn("kitti_velodyne: no Tr in {}: the ground truth stays in the camera frame",
               calib.string());
  }
  const core::Pose3& Tr = T_cam0_velo_;
  for (std::size_t i = 0; i < n; ++i) {
    const core::Pose3 velo = Tr.inverse() * poses->pose(static_cast<std::size_t>(first) + i) * Tr;
    if (Status s = ground_truth_.append(files_[i].stamp, velo); !s) return s;
  }
  fs::path dir = options_.ground_truth_dir;
  if (dir.empty()) {
    const std::string key = fs::absolute(folder, ec).string() + "|" +
                            fs::absolute(gt, ec).string() + "|" + std::to_string(first);
    char hex[17];
    std::snprintf(hex, sizeof(hex), "%016zx", std::hash<std::string>()(key));
    dir = fs::temp_directory_path(ec) / "omnimapper_kitti_velodyne" / hex;
  }
  fs::create_directories(dir, ec);
  ground_truth_path_ = dir / "ground_truth.tum";
  if (Status s = io::writeTum(ground_truth_path_, ground_truth_); !s) {
    return Status::Error(kName + "cannot write the ground truth: " + s.message());
  }
  return Status::Ok();
}

core::TimeRange KittiVelodyneReader::timeSpan() const {
  return core::TimeRange::between(files_.front().stamp, files_.back().stamp);
}

std::optional<fs::path> KittiVelodyneReader::groundTruthPath() const {
  if (ground_truth_path_.empty()) return std::nullopt;
  return ground_truth_path_;
}

std::vector<fs::path> KittiVelodyneReader::files() const {
  std::vector<fs::path> out;
  for (const File& f : files_) out.push_back(f.path);
  return out;
}

core::Element KittiVelodyneReader::makeElement(std::size_t i) const {
  core::Element e;
  e.id = i;
  e.stamp = files_[i].stamp;
  e.sensor = options_.sensor;
  e.location.path = files_[i].path.string();
  e.location.index = i;
  return e;
}

Result<std::optional<core::Element>> KittiVelodyneReader::readNext() {
  if (cursor_ >= files_.size()) return std::optional<core::Element>();
  return std::optional<core::Element>(makeElement(cursor_++));
}

Result<std::optional<core::Element>> KittiVelodyneReader::readNext(const std::string& sensor) {
  if (sensor != options_.sensor) {
    return Status::Error(std::string(kName) + "unknown sensor '" + sensor + "' (this reader has '" +
                         options_.sensor + "')");
  }
  if (sensor_cursor_ >= files_.size()) return std::optional<core::Element>();
  return std::optional<core::Element>(makeElement(sensor_cursor_++));
}

Result<std::shared_ptr<const core::RawData>> KittiVelodyneReader::loadRaw(
    const core::Element& element) {
  const std::uint64_t i = element.location.index;
  if (element.sensor != options_.sensor || i >= files_.size() || files_[i].stamp != element.stamp) {
    return Status::Error(kName + ("element " + std::to_string(element.id)) +
                         " is not one of this reader's");
  }
  auto cloud = registration::readKittiBin(files_[i].path);
  if (!cloud.ok()) return Status::Error(kName + cloud.error());
  return std::shared_ptr<const core::RawData>(std::move(cloud).value());
}

namespace {

// The reader's parameters (docs/plugins/kitti_velodyne.md).
Result<KittiVelodyneOptions> kittiVelodyneOptionsFrom(const core::ParameterMap& p) {
  KittiVelodyneOptions o;
  io::OrderPolicy policy = io::OrderPolicy::kFail;
  if (Status s = detail::readDatasetParams(
          p, {"sensor", "ground_truth", "first_frame", "ground_truth_dir"}, &o.folder, &policy);
      !s)
    return s;
  detail::ParamReader r(p);
  r.text("sensor", &o.sensor);
  r.text("ground_truth", &o.ground_truth);
  if (!r.ok()) return r.status();
  auto first = p.getInt("first_frame", -1);
  if (!first.ok()) return first.status();
  if (*first < -1 || *first > 1000000000) {
    return Status::Error(p.describeKey("first_frame") +
                         ": must be a frame index >= 0 (or -1: the first file's frame)");
  }
  o.first_frame = static_cast<long>(*first);
  r.text("ground_truth_dir", &o.ground_truth_dir);
  if (!r.ok()) return r.status();
  return o;
}

}  // namespace

Status registerKittiVelodyneReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "kitti_velodyne",
      detail::readerFactory(&kittiVelodyneOptionsFrom, &KittiVelodyneReader::open));
}

}  // namespace omnimapper::plugins
