#include "omnimapper/plugins/euroc_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/text_fields.h"
#include "omnimapper/io/text_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "text_numbers.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kImuColumns = 7;
constexpr std::size_t kGroundTruthColumns = 17;

using detail::parseDouble;
using detail::parseInt64;
using detail::where;

// One data line of an ASL CSV: the integer-ns stamp and `columns - 1` finite numbers.
// The error says what was expected; the caller prefixes file:line.
Status parseRow(const std::string& line, std::size_t columns, const char* layout, Timestamp* stamp,
                std::vector<double>* values) {
  const std::vector<std::string> f = io::splitCommaFields(line);
  if (f.size() != columns) {
    return Status::Error("expected " + std::to_string(columns) + " comma-separated values (" +
                         layout + "), found " + std::to_string(f.size()));
  }
  std::int64_t ns = 0;
  if (!parseInt64(f[0], &ns)) {
    return Status::Error("timestamp '" + f[0] + "' is not an integer number of nanoseconds");
  }
  *stamp = Timestamp(ns);
  values->resize(columns - 1);
  for (std::size_t k = 1; k < columns; ++k) {
    if (!parseDouble(f[k], &(*values)[k - 1])) {
      return Status::Error("column " + std::to_string(k + 1) + " '" + f[k] +
                           "' is not a finite number");
    }
  }
  return Status::Ok();
}

// Calls `row(line_number, text)` for every data line (not blank, not '#').
template <typename Row>
Status forEachDataLine(const std::string& text, const Row& row) {
  std::istringstream in(text);
  std::string line;
  std::uint32_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string t = io::trimBlanks(line);
    if (t.empty() || t[0] == '#') continue;
    if (Status s = row(n, t); !s) return s;
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<EurocGroundTruthState>> readEurocGroundTruth(const fs::path& file) {
  auto text = io::readWholeFile(file);
  if (!text.ok()) return Status::Error("euroc: " + text.error());
  std::vector<EurocGroundTruthState> out;
  std::vector<double> v;
  const Status s = forEachDataLine(*text, [&](std::uint32_t line, const std::string& t) {
    EurocGroundTruthState g;
    if (Status r = parseRow(t, kGroundTruthColumns, "t[ns], p xyz, q wxyz, v xyz, b_w xyz, b_a xyz",
                            &g.stamp, &v);
        !r) {
      return Status::Error("euroc: " + where(file, line) + r.message());
    }
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 0.01) {
      return Status::Error("euroc: " + where(file, line) + "quaternion (w, x, y, z) has norm " +
                           std::to_string(q.norm()) + ", expected a unit quaternion");
    }
    if (!out.empty() && !(out.back().stamp < g.stamp)) {
      return Status::Error("euroc: " + where(file, line) + "timestamp " + g.stamp.toString() +
                           " s is not after the previous row's " + out.back().stamp.toString() +
                           " s");
    }
    g.T_world_body = core::Pose3(q, Eigen::Vector3d(v[0], v[1], v[2]));
    g.velocity = Eigen::Vector3d(v[7], v[8], v[9]);
    g.bias.gyro = Eigen::Vector3d(v[10], v[11], v[12]);
    g.bias.accel = Eigen::Vector3d(v[13], v[14], v[15]);
    out.push_back(g);
    return Status::Ok();
  });
  if (!s) return s;
  return out;
}

namespace {

// The numbers after `key:` in a sensor.yaml, up to the end of the line, or inside the
// `[...]` of a `data:` list that follows the key (T_BS).
std::optional<std::vector<double>> yamlNumbers(const std::string& text, const std::string& key) {
  std::size_t at = 0;
  while ((at = text.find(key + ":", at)) != std::string::npos) {
    // Only a key at the start of a line (after blanks) counts.
    std::size_t b = at;
    while (b > 0 && (text[b - 1] == ' ' || text[b - 1] == '\t')) --b;
    if (b == 0 || text[b - 1] == '\n') break;
    at += key.size();
  }
  if (at == std::string::npos) return std::nullopt;
  std::size_t start = at + key.size() + 1;
  std::size_t end = text.find('\n', start);
  std::string body = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
  const std::size_t data = text.find("data:", start);
  if (io::trimBlanks(body.substr(0, body.find('#'))).empty() && data != std::string::npos) {
    const std::size_t open = text.find('[', data), close = text.find(']', data);
    if (open == std::string::npos || close == std::string::npos || close < open)
      return std::nullopt;
    body = text.substr(open + 1, close - open - 1);
  } else {
    body = body.substr(0, body.find('#'));
  }
  std::replace(body.begin(), body.end(), '\n', ' ');  // a list may span lines
  std::vector<double> out;
  for (const std::string& f : io::splitCommaFields(body)) {
    const std::string t = io::trimBlanks(f);
    if (t.empty()) continue;
    double x = 0.0;
    if (!parseDouble(t, &x)) return std::nullopt;
    out.push_back(x);
  }
  return out;
}

}  // namespace

Status EurocOptions::validate() const {
  if (folder.empty()) return Status::Error("euroc: no sequence folder given (path)");
  if (!(gyro_saturation >= 0.0) || !std::isfinite(gyro_saturation) || !(accel_saturation >= 0.0) ||
      !std::isfinite(accel_saturation)) {
    return Status::Error("euroc: gyro_saturation and accel_saturation must be >= 0 (0: off)");
  }
  return Status::Ok();
}

Result<EurocImuCalibration> readEurocImuCalibration(const fs::path& file) {
  auto text = io::readWholeFile(file);
  if (!text.ok()) return Status::Error("euroc: " + text.error());
  const std::string name = file.filename().string();
  auto tbs = yamlNumbers(*text, "T_BS");
  if (!tbs || tbs->size() != 16) {
    return Status::Error("euroc: " + name + ": T_BS must be a 4x4 matrix (data: [16 numbers])");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = (*tbs)[static_cast<std::size_t>(4 * r + c)];
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 ||
      R.determinant() < 0.0) {
    return Status::Error("euroc: " + name + ": the rotation block of T_BS is not a rotation");
  }
  EurocImuCalibration c;
  c.T_body_imu = core::Pose3::fromMatrix(m);
  struct Key {
    const char* key;
    double* target;
  };
  const Key keys[] = {{"rate_hz", &c.rate_hz},
                      {"gyroscope_noise_density", &c.gyro_noise_density},
                      {"gyroscope_random_walk", &c.gyro_random_walk},
                      {"accelerometer_noise_density", &c.accel_noise_density},
                      {"accelerometer_random_walk", &c.accel_random_walk}};
  for (const Key& k : keys) {
    auto v = yamlNumbers(*text, k.key);
    if (v && v->size() == 1) *k.target = v->front();
  }
  return c;
}

namespace {

// The error for a saturated sample; the message names the axis group and the bound.
Status saturationError(const std::string& where, bool gyro, const EurocOptions& options) {
  return Status::Error("euroc: " + where +
                       (gyro ? "angular velocity reaches gyro_saturation " +
                                   std::to_string(options.gyro_saturation) + " rad/s"
                             : "acceleration reaches accel_saturation " +
                                   std::to_string(options.accel_saturation) + " m/s^2") +
                       " (error_policy skip drops saturated samples)");
}

}  // namespace

Status EurocReader::readImu(const fs::path& imu_file, const EurocOptions& options) {
  auto text = io::readWholeFile(imu_file);
  if (!text.ok()) return Status::Error("euroc: " + text.error());
  imu_path_ = imu_file;
  const bool strict = options.error_policy == io::OrderPolicy::kFail;
  std::vector<double> v;
  Status parsed = forEachDataLine(*text, [&](std::uint32_t line, const std::string& t) {
    Sample s;
    s.line = line;
    if (Status p = parseRow(t, kImuColumns, "t[ns], w xyz [rad/s], a xyz [m/s^2]", &s.stamp, &v);
        !p) {
      if (strict) return Status::Error("euroc: " + where(imu_file, line) + p.message());
      ++stats_.malformed_skipped;
      return Status::Ok();
    }
    s.gyro = Eigen::Vector3d(v[0], v[1], v[2]);
    s.accel = Eigen::Vector3d(v[3], v[4], v[5]);
    const bool gyro_sat =
        options.gyro_saturation > 0.0 && s.gyro.cwiseAbs().maxCoeff() >= options.gyro_saturation;
    const bool accel_sat =
        options.accel_saturation > 0.0 && s.accel.cwiseAbs().maxCoeff() >= options.accel_saturation;
    if (gyro_sat || accel_sat) {
      if (strict) return saturationError(where(imu_file, line), gyro_sat, options);
      ++stats_.saturated_skipped;
      return Status::Ok();
    }
    samples_.push_back(s);
    return Status::Ok();
  });
  if (!parsed) return parsed;
  io::OrderCounts counts;
  const auto at = [&](const Sample& s) { return where(imu_file, s.line); };
  const auto ref = [](const Sample& s) { return "line " + std::to_string(s.line); };
  if (Status s = io::applyOrderPolicy(samples_, options.error_policy, "euroc: ", at, ref, &counts);
      !s) {
    return s;
  }
  if (samples_.empty()) {
    return Status::Error("euroc: " + imu_file.string() + ": no IMU sample");
  }
  stats_.add(counts);
  stats_.samples = samples_.size();
  for (std::size_t k = 1; k < samples_.size(); ++k) {
    const double gap = core::secondsBetween(samples_[k - 1].stamp, samples_[k].stamp);
    stats_.max_gap_s = std::max(stats_.max_gap_s, gap);
  }
  warnDropped(counts);
  return Status::Ok();
}

void EurocReader::warnDropped(const io::OrderCounts& counts) const {
  const std::size_t dropped = stats_.malformed_skipped + stats_.saturated_skipped +
                              counts.dropped_unsorted + counts.dropped_duplicates;
  if (dropped == 0) return;
  detail::logger("euroc")->warn(
      "{}: dropped {} malformed, {} saturated, {} out-of-order and {} duplicate sample(s) "
      "(error_policy){}",
      imu_path_.filename().string(), stats_.malformed_skipped, stats_.saturated_skipped,
      counts.dropped_unsorted, counts.dropped_duplicates,
      counts.first_problem.empty() ? "" : "; first: " + counts.first_problem);
}

Result<std::unique_ptr<EurocReader>> EurocReader::open(const EurocOptions& options) {
  if (Status s = options.validate(); !s) return s;
  std::error_code ec;
  fs::path mav0 = options.folder / "mav0";
  if (!fs::is_directory(mav0, ec)) mav0 = options.folder;
  const fs::path imu_file = mav0 / "imu0" / "data.csv";
  if (!fs::is_regular_file(imu_file, ec)) {
    return Status::Error("euroc: " + options.folder.string() +
                         ": no mav0/imu0/data.csv (expected the EuRoC ASL layout)");
  }
  std::unique_ptr<EurocReader> r(new EurocReader());
  if (Status s = r->readImu(imu_file, options); !s) return s;

  for (const char* folder : {"state_groundtruth_estimate0", "gt0"}) {
    const fs::path gt = mav0 / folder / "data.csv";
    if (!fs::is_regular_file(gt, ec)) continue;
    auto states = readEurocGroundTruth(gt);
    if (!states.ok()) return states.status();
    r->gt_ = std::move(states).value();
    r->gt_path_ = gt;
    break;
  }
  const fs::path yaml = mav0 / "imu0" / "sensor.yaml";
  if (fs::is_regular_file(yaml, ec)) {
    auto c = readEurocImuCalibration(yaml);
    if (!c.ok()) return c.status();
    r->calibration_ = *c;
  }
  return r;
}

Result<EurocOptions> EurocReader::optionsFrom(const core::ParameterMap& p) {
  EurocOptions o;
  if (Status s = detail::readDatasetParams(p, {"gyro_saturation", "accel_saturation"}, &o.folder,
                                           &o.error_policy);
      !s)
    return s;
  auto g = detail::getDoubleInRange(p, "gyro_saturation", 0.0, 0.0, 1e6, true);
  if (!g.ok()) return g.status();
  auto a = detail::getDoubleInRange(p, "accel_saturation", 0.0, 0.0, 1e6, true);
  if (!a.ok()) return a.status();
  o.gyro_saturation = *g;
  o.accel_saturation = *a;
  return o;
}

std::map<std::string, core::Pose3> EurocReader::sensorExtrinsics() const {
  if (!calibration_) return {};
  return {{"imu", calibration_->T_body_imu}};
}

core::TimeRange EurocReader::timeSpan() const {
  if (samples_.empty()) return {};
  return {samples_.front().stamp, samples_.back().stamp};
}

std::optional<EurocGroundTruthState> EurocReader::nearestGroundTruth(Timestamp t,
                                                                     double tolerance_s) const {
  if (gt_.empty()) return std::nullopt;
  auto it =
      std::lower_bound(gt_.begin(), gt_.end(), t,
                       [](const EurocGroundTruthState& g, Timestamp s) { return g.stamp < s; });
  const EurocGroundTruthState* best = nullptr;
  double best_dt = 0.0;
  for (auto c : {it, it == gt_.begin() ? gt_.end() : std::prev(it)}) {
    if (c == gt_.end()) continue;
    const double d = std::abs(core::secondsBetween(t, c->stamp));
    if (best == nullptr || d < best_dt) {
      best = &*c;
      best_dt = d;
    }
  }
  if (best == nullptr || best_dt > tolerance_s) return std::nullopt;
  return *best;
}

core::Element EurocReader::makeElement(std::size_t index) const {
  const Sample& s = samples_[index];
  core::Element e;
  e.id = index;
  e.stamp = s.stamp;
  e.sensor = "imu";
  e.location.path = imu_path_.string();
  e.location.line = s.line;
  e.location.index = index;
  auto raw = std::make_shared<core::ImuSample>();
  raw->angular_velocity = s.gyro;
  raw->linear_acceleration = s.accel;
  e.raw = std::move(raw);
  return e;
}

Result<std::optional<core::Element>> EurocReader::readNext() {
  if (cursor_ >= samples_.size()) return std::optional<core::Element>();
  return std::optional<core::Element>(makeElement(cursor_++));
}

Result<std::optional<core::Element>> EurocReader::readNext(const std::string& sensor) {
  if (sensor != "imu") return Status::Error("euroc: unknown sensor '" + sensor + "' (it has: imu)");
  if (sensor_cursor_ >= samples_.size()) return std::optional<core::Element>();
  return std::optional<core::Element>(makeElement(sensor_cursor_++));
}

Result<std::shared_ptr<const core::RawData>> EurocReader::loadRaw(const core::Element& element) {
  if (element.sensor != "imu" || element.location.index >= samples_.size() ||
      samples_[element.location.index].stamp != element.stamp) {
    return Status::Error("euroc: element " + std::to_string(element.id) +
                         " does not point at a sample of this reader (" +
                         element.location.toString() + ")");
  }
  return makeElement(element.location.index).raw;
}

Status registerEurocReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "euroc", detail::readerFactory(&EurocReader::optionsFrom, &EurocReader::open));
}

}  // namespace omnimapper::plugins
