#include "omnimapper/plugins/kaist_reader.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numeric>

#include "dataset_folder.h"
#include "omnimapper/core/base/suggest.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/text_fields.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "text_numbers.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRotationTolerance = 1e-3;

using io::splitCommaFields;
using io::trimBlanks;

// Blank- or comma-separated tokens (the calibration files use blanks).
std::vector<std::string> splitTokens(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  if (!item.empty()) out.push_back(item);
  return out;
}

using detail::parseDouble;
using detail::parseInt64;
using detail::where;

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// What each sensor's CSV holds. `fields` counts the stamp; 0 = 8 or 17 (imu).
struct SensorSpec {
  const char* id;
  const char* file;       // under sensor_data/
  const char* bin_dir;    // clouds only
  const char* extrinsic;  // under calibration/, or null
  std::size_t fields;
  const char* layout;  // for messages
};

const SensorSpec kSpecs[] = {
    {"encoder", "encoder.csv", nullptr, nullptr, 3, "stamp,left_count,right_count"},
    {"imu", "xsens_imu.csv", nullptr, "Vehicle2IMU.txt", 0,
     "stamp,qx,qy,qz,qw,roll,pitch,yaw[,gx,gy,gz,ax,ay,az,mx,my,mz]"},
    {"fog", "fog.csv", nullptr, "Vehicle2FOG.txt", 4, "stamp,d_roll,d_pitch,d_yaw"},
    {"altimeter", "altimeter.csv", nullptr, nullptr, 2, "stamp,altitude"},
    {"gps", "gps.csv", nullptr, "Vehicle2GPS.txt", 13, "stamp,latitude,longitude,altitude,c0..c8"},
    {"vrs_gps", "vrs_gps.csv", nullptr, "Vehicle2VRS.txt", 17,
     "stamp,latitude,longitude,x_coordinate,y_coordinate,altitude,fix_state,number_of_sat,"
     "horizontal_precision,lat_std,lon_std,altitude_std,heading_valid,heading_magnet,speed_knot,"
     "speed_km,GNVTG_mode"},
    {"velodyne_left", "VLP_left_stamp.csv", "VLP_left", "Vehicle2LeftVLP.txt", 1, "stamp"},
    {"velodyne_right", "VLP_right_stamp.csv", "VLP_right", "Vehicle2RightVLP.txt", 1, "stamp"},
};

// data_stamp.csv tokens -> sensor id; the sensors this reader does not support map to "".
const std::map<std::string, std::string>& eventTokens() {
  static const std::map<std::string, std::string> kTokens = {
      {"encoder", "encoder"},
      {"imu", "imu"},
      {"xsens_imu", "imu"},
      {"fog", "fog"},
      {"altimeter", "altimeter"},
      {"gps", "gps"},
      {"vrs", "vrs_gps"},
      {"vrs_gps", "vrs_gps"},
      {"velodyne_left", "velodyne_left"},
      {"vlp_left", "velodyne_left"},
      {"velodyne_right", "velodyne_right"},
      {"vlp_right", "velodyne_right"},
      {"sick_back", ""},
      {"sick_middle", ""},
      {"stereo", ""},
  };
  return kTokens;
}

io::NumericRecord::Columns columnsOf(std::vector<std::string> names) {
  return std::make_shared<const std::vector<std::string>>(std::move(names));
}

struct FirstFix {
  Timestamp stamp;
  core::Geodetic where;
};

// The values of one row (stamp excluded), checked per sensor. vrs_gps's last
// field (GNVTG_mode, a character) is not kept.
Status parseRow(const std::string& text, const fs::path& file, std::uint64_t line,
                const SensorSpec& spec, std::size_t* fields_expected, Timestamp* stamp,
                std::vector<double>* values) {
  const std::vector<std::string> f = splitCommaFields(text);
  const std::string at = where(file, line);
  std::size_t expected = *fields_expected;
  if (expected == 0) {  // imu: the first row decides the version
    if (f.size() != 8 && f.size() != 17) {
      return Status::Error(at +
                           "expected 8 (orientation only) or 17 (full IMU) comma-separated "
                           "fields (" +
                           spec.layout + "), found " + std::to_string(f.size()));
    }
    expected = f.size();
  }
  if (f.size() != expected) {
    return Status::Error(at + "expected " + std::to_string(expected) + " comma-separated fields (" +
                         spec.layout + "), found " + std::to_string(f.size()));
  }
  std::int64_t ns = 0;
  if (!parseInt64(f[0], &ns)) {
    return Status::Error(at + "stamp '" + f[0] + "' is not an integer number of nanoseconds");
  }
  const bool vrs = std::strcmp(spec.id, "vrs_gps") == 0;
  const std::size_t numeric = vrs ? f.size() - 1 : f.size();
  values->clear();
  for (std::size_t k = 1; k < numeric; ++k) {
    double v = 0.0;
    if (!parseDouble(f[k], &v)) {
      return Status::Error(at + "field " + std::to_string(k + 1) + ": '" + f[k] +
                           "' is not a finite number");
    }
    values->push_back(v);
  }
  const std::string id = spec.id;
  const std::vector<double>& v = *values;
  if (id == "encoder") {
    std::int64_t c = 0;
    if (!parseInt64(f[1], &c) || !parseInt64(f[2], &c)) {
      return Status::Error(at + "left_count and right_count must be integer tick counts");
    }
  } else if (id == "imu") {
    const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
    if (std::abs(norm - 1.0) > 1e-2) {
      return Status::Error(at + "qx,qy,qz,qw has norm " + std::to_string(norm) +
                           ", expected a unit quaternion");
    }
  } else if (id == "gps" || vrs) {
    const double lat = v[0], lon = v[1];
    if (std::abs(lat) > 90.0 || std::abs(lon) > 180.0) {
      return Status::Error(at + "latitude/longitude " + f[1] + ", " + f[2] +
                           " out of range (expected degrees)");
    }
    if (!vrs && !(v[3] > 0.0 && v[7] > 0.0 && v[11] > 0.0)) {
      return Status::Error(at + "the covariance c0..c8 needs positive diagonal entries c0, c4, c8");
    }
    if (vrs && !(v[8] > 0.0 && v[9] > 0.0 && v[10] > 0.0)) {
      return Status::Error(at + "lat_std, lon_std and altitude_std must be > 0 m");
    }
  }
  *fields_expected = expected;
  *stamp = Timestamp(ns);
  return Status::Ok();
}

bool isSkippable(const std::string& trimmed) { return trimmed.empty() || trimmed[0] == '#'; }

const SensorSpec& specOf(const std::string& id) {
  for (const SensorSpec& s : kSpecs) {
    if (id == s.id) return s;
  }
  return kSpecs[0];  // unreachable: ids come from kSpecs
}

// Little-endian float32 from 4 bytes, independent of the host's byte order.
float floatLe(const unsigned char* b) {
  const std::uint32_t u =
      static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
      (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  float f;
  std::memcpy(&f, &u, sizeof(f));
  return f;
}

}  // namespace

const std::vector<std::string>& kaistSensorIds() {
  static const std::vector<std::string> kIds = [] {
    std::vector<std::string> ids;
    for (const SensorSpec& s : kSpecs) ids.push_back(s.id);
    return ids;
  }();
  return kIds;
}

// ---- calibration ----------------------------------------------------------------------

Result<KaistEncoderParameters> readKaistEncoderParameters(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return Status::Error("kaist: cannot open '" + file.string() + "'");
  struct Key {
    const char* name;  // as written in the file, lower case
    double* out;
    bool found;
  };
  KaistEncoderParameters p;
  Key keys[] = {{"encoder resolution", &p.resolution, false},
                {"encoder left wheel diameter", &p.left_wheel_diameter, false},
                {"encoder right wheel diameter", &p.right_wheel_diameter, false},
                {"encoder wheel base", &p.wheel_base, false}};
  std::string text;
  std::uint64_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos) continue;  // the title line
    std::string key = trimBlanks(text.substr(0, colon));
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    for (Key& k : keys) {
      if (key != k.name) continue;
      const std::string value = trimBlanks(text.substr(colon + 1));
      double v = 0.0;
      if (!parseDouble(value, &v) || !(v > 0.0)) {
        return Status::Error("kaist: " + where(file, line) + text.substr(0, colon) +
                             ": expected a positive number, found '" + value + "'");
      }
      *k.out = v;
      k.found = true;
    }
  }
  for (const Key& k : keys) {
    if (!k.found) {
      std::string name = k.name;
      name[0] = 'E';
      return Status::Error("kaist: " + file.filename().string() + ": no '" + name +
                           ": <number>' line (expected resolution, left/right wheel diameter in "
                           "metres and wheel base in metres)");
    }
  }
  return p;
}

Result<core::Pose3> readKaistExtrinsic(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return Status::Error("kaist: cannot open '" + file.string() + "'");
  std::optional<std::vector<double>> r, t;
  std::uint64_t r_line = 0;
  std::string text;
  std::uint64_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::string s = trimBlanks(text);
    const bool is_r = s.rfind("R:", 0) == 0, is_t = s.rfind("T:", 0) == 0;
    if (!is_r && !is_t) continue;
    const std::size_t want = is_r ? 9 : 3;
    std::vector<double> v;
    for (const std::string& tok : splitTokens(s.substr(2))) {
      double x = 0.0;
      if (!parseDouble(tok, &x)) {
        return Status::Error("kaist: " + where(file, line) + (is_r ? "R" : "T") + ": '" + tok +
                             "' is not a finite number");
      }
      v.push_back(x);
    }
    if (v.size() != want) {
      return Status::Error("kaist: " + where(file, line) + (is_r ? "R" : "T") + ": expects " +
                           std::to_string(want) + " numbers, found " + std::to_string(v.size()));
    }
    (is_r ? r : t) = v;
    if (is_r) r_line = line;
  }
  if (!r || !t) {
    return Status::Error("kaist: " + file.filename().string() + ": no '" + (r ? "T:" : "R:") +
                         "' line (expected 'R: r11 r12 r13 r21 r22 r23 r31 r32 r33' and "
                         "'T: tx ty tz', p_vehicle = R p_sensor + T)");
  }
  Eigen::Matrix3d R;
  R << (*r)[0], (*r)[1], (*r)[2], (*r)[3], (*r)[4], (*r)[5], (*r)[6], (*r)[7], (*r)[8];
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (!(off <= kRotationTolerance) || !(std::abs(det - 1.0) <= kRotationTolerance)) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "max |R^T R - I| = %.3g, det = %.6g", off, det);
    return Status::Error("kaist: " + where(file, r_line) + "R is not a rotation (" + buf +
                         "); expected orthonormal with det 1 within 1e-3");
  }
  // Files print R to a few digits; the polar factor U V^T is the nearest
  // rotation in the Frobenius norm (it moves R least).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d nearest = svd.matrixU() * svd.matrixV().transpose();
  return core::Pose3(Eigen::Quaterniond(nearest).normalized(),
                     Eigen::Vector3d((*t)[0], (*t)[1], (*t)[2]));
}

// ---- opening --------------------------------------------------------------------------

Result<KaistOptions> KaistReader::optionsFrom(const core::ParameterMap& p) {
  KaistOptions o;
  if (Status s = detail::readDatasetParams(p, {"sensors", "enu_origin", "vrs_fix_only"}, &o.folder,
                                           &o.error_policy);
      !s)
    return s;
  auto sensors = p.getString("sensors", "");
  if (!sensors.ok()) return sensors.status();
  o.sensors = detail::splitList(*sensors);
  for (const std::string& s : o.sensors) {
    const auto& ids = kaistSensorIds();
    if (std::find(ids.begin(), ids.end(), s) == ids.end()) {
      const std::string guess = core::closestMatch(s, ids);
      std::string known;
      for (const auto& id : ids) known += (known.empty() ? "" : ", ") + id;
      return Status::Error(p.describeKey("sensors") + ": unknown sensor '" + s + "'" +
                           (guess.empty() ? "" : "; did you mean '" + guess + "'?") +
                           " (known: " + known + ")");
    }
  }
  if (p.contains("enu_origin")) {
    auto v = p.getVector("enu_origin");
    if (!v.ok()) return v.status();
    if (v->size() != 3 || std::abs((*v)[0]) > 90.0 || std::abs((*v)[1]) > 180.0) {
      return Status::Error(p.describeKey("enu_origin") +
                           ": expected [latitude, longitude, altitude] (degrees, degrees, metres)");
    }
    o.enu_origin = core::Geodetic{(*v)[0], (*v)[1], (*v)[2]};
  }
  auto fix_only = p.getBool("vrs_fix_only", false);
  if (!fix_only.ok()) return fix_only.status();
  o.vrs_fix_only = *fix_only;
  return o;
}

// EncoderParameter.txt (for the encoder) and the Vehicle2<sensor>.txt extrinsics.
Status KaistReader::readCalibration(const fs::path& calib) {
  std::error_code ec;
  for (Sensor& s : sensors_) {
    const SensorSpec& spec = specOf(s.id);
    if (s.id == "encoder") {
      auto p = readKaistEncoderParameters(calib / "EncoderParameter.txt");
      if (!p.ok()) return p.status();
      encoder_ = *p;
    }
    if (spec.extrinsic != nullptr && fs::is_regular_file(calib / spec.extrinsic, ec)) {
      auto T = readKaistExtrinsic(calib / spec.extrinsic);
      if (!T.ok()) return T.status();
      extrinsics_[s.id] = *T;
    }
  }
  return Status::Ok();
}

// Latitude, longitude and altitude of a GPS sensor's first kept row (re-read from its line).
core::Geodetic KaistReader::firstFixOf(const Sensor& s) {
  std::ifstream in(s.file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(s.rows.front().offset));
  std::string text;
  std::getline(in, text);
  const std::vector<std::string> f = splitCommaFields(text);
  const std::size_t alt = s.id == "gps" ? 3 : 5;
  return core::Geodetic{std::strtod(f[1].c_str(), nullptr), std::strtod(f[2].c_str(), nullptr),
                        std::strtod(f[alt].c_str(), nullptr)};
}

Result<std::unique_ptr<KaistReader>> KaistReader::open(const KaistOptions& options) {
  std::error_code ec;
  if (options.folder.empty()) return Status::Error("kaist: no sequence folder given (path)");
  if (Status s = detail::checkDatasetFolder("kaist", "sequence", options.folder); !s) return s;
  const fs::path data = options.folder / "sensor_data";
  const fs::path calib = options.folder / "calibration";
  const fs::path stamps = data / "data_stamp.csv";
  if (!fs::is_regular_file(stamps, ec)) {
    return Status::Error("kaist: no " + stamps.string() +
                         " (expected a KAIST Urban sequence folder holding sensor_data/)");
  }

  std::unique_ptr<KaistReader> reader(new KaistReader());
  reader->folder_ = options.folder;
  for (const SensorSpec& spec : kSpecs) {
    const bool requested =
        std::find(options.sensors.begin(), options.sensors.end(), spec.id) != options.sensors.end();
    if (!options.sensors.empty() && !requested) continue;
    const fs::path file = data / spec.file;
    if (!fs::is_regular_file(file, ec)) {
      if (requested) {
        return Status::Error("kaist: sensor '" + std::string(spec.id) + "': no file " +
                             file.string());
      }
      continue;
    }
    Sensor s;
    s.id = spec.id;
    s.file = file;
    if (spec.bin_dir != nullptr) s.bin_folder = data / spec.bin_dir;
    reader->sensors_.push_back(std::move(s));
  }
  if (reader->sensors_.empty()) {
    return Status::Error("kaist: no sensor files in '" + data.string() +
                         "' (expected encoder.csv, xsens_imu.csv, gps.csv, ...)");
  }

  // Calibration first: the encoder integration needs it.
  if (Status st = reader->readCalibration(calib); !st) return st;

  std::optional<FirstFix> first_fix;
  for (Sensor& s : reader->sensors_) {
    if (Status st = reader->indexSensor(s, options); !st) return st;
    if (s.id == "encoder") {
      if (Status st = reader->integrateEncoder(s); !st) return st;
    }
    // The ENU origin: the earliest kept fix of the GPS files read.
    if ((s.id == "gps" || s.id == "vrs_gps") && !s.rows.empty() &&
        (!first_fix || s.rows.front().stamp < first_fix->stamp)) {
      first_fix = FirstFix{s.rows.front().stamp, firstFixOf(s)};
    }
  }
  if (options.enu_origin) {
    reader->enu_origin_ = options.enu_origin;
  } else if (first_fix) {
    reader->enu_origin_ = first_fix->where;
  }
  if (reader->enu_origin_) reader->enu_.emplace(*reader->enu_origin_);

  if (Status st = reader->indexEvents(stamps, options.error_policy); !st) return st;
  return reader;
}

// The payload column names and the kind of a sensor (from its id).
void KaistReader::describeSensor(const std::string& id, io::NumericRecord::Columns* names,
                                 Kind* kind) {
  if (id == "encoder") {
    *names = columnsOf({"x", "y", "theta", "left_count", "right_count"});
  } else if (id == "fog") {
    *names = columnsOf({"d_roll", "d_pitch", "d_yaw"});
  } else if (id == "altimeter") {
    *names = columnsOf({"altitude"});
  } else if (id == "gps") {
    *names = columnsOf(
        {"x", "y", "z", "sigma_x", "sigma_y", "sigma_z", "latitude", "longitude", "altitude"});
  } else if (id == "vrs_gps") {
    *names = columnsOf({"x", "y", "z", "sigma_x", "sigma_y", "sigma_z", "latitude", "longitude",
                        "altitude", "fix_state", "number_of_sat", "utm_x", "utm_y"});
  }
  *kind = id == "encoder"     ? Kind::kEncoder
          : id == "imu"       ? Kind::kImu
          : id == "fog"       ? Kind::kFog
          : id == "altimeter" ? Kind::kAltimeter
          : id == "gps"       ? Kind::kGps
          : id == "vrs_gps"   ? Kind::kVrs
                              : Kind::kVelodyne;
}

// Reads every row of a sensor file (stamp, byte offset, line); malformed rows are an error
// (fail) or counted, VRS rows without an RTK fix go to s.filtered when asked.
Status KaistReader::readRows(Sensor& s, const KaistOptions& options, std::size_t* malformed,
                             std::string* first_problem) {
  const SensorSpec& spec = specOf(s.id);
  auto lines = io::LineSource::openPlain(s.file);
  if (!lines.ok()) return Status::Error("kaist: " + lines.error());
  std::size_t fields = spec.fields;
  std::vector<double> values;
  const Status read = lines->forEach("kaist: ", [&](const std::string& text) {
    const std::uint64_t line = lines->lineNumber();
    if (isSkippable(trimBlanks(text))) return Status::Ok();
    Row r{Timestamp(), lines->lineOffset(), line};
    if (Status st = parseRow(text, s.file, line, spec, &fields, &r.stamp, &values); !st) {
      if (options.error_policy == io::OrderPolicy::kFail) {
        return Status::Error("kaist: " + st.message());
      }
      if (first_problem->empty()) *first_problem = st.message();
      ++*malformed;
      return Status::Ok();
    }
    if (s.id == "vrs_gps" && options.vrs_fix_only && values[5] != 4.0) {
      s.filtered.push_back(r.stamp);
    } else {
      s.rows.push_back(r);
    }
    return Status::Ok();
  });
  if (!read) return read;
  s.columns = fields;
  return Status::Ok();
}

Status KaistReader::indexSensor(Sensor& s, const KaistOptions& options) {
  std::size_t malformed = 0;
  std::string first_problem;
  if (Status st = readRows(s, options, &malformed, &first_problem); !st) return st;
  const auto at = [&](const Row& r) { return where(s.file, r.line); };
  const auto fail = [&](const Row& r, const Row& prev, bool dup) {
    return "kaist: " + where(s.file, r.line) + "stamp " + std::to_string(r.stamp.nanoseconds()) +
           " ns " + (dup ? "repeats" : "is before") + " the one at line " +
           std::to_string(prev.line) + " (" + std::to_string(prev.stamp.nanoseconds()) +
           " ns); stamps must increase (error_policy: skip or reorder)";
  };
  io::OrderCounts order;
  if (Status st = io::applyOrderPolicyWith(s.rows, options.error_policy, at, fail, &order); !st) {
    return st;
  }
  if (first_problem.empty()) first_problem = order.first_problem;
  std::sort(s.filtered.begin(), s.filtered.end());
  describeSensor(s.id, &s.names, &s.kind);
  stats_.malformed_skipped += malformed;
  stats_.add(order);
  if (malformed + order.dropped_unsorted + order.dropped_duplicates > 0) {
    detail::logger("plugin.kaist")
        ->warn("kaist: {}: dropped {} malformed, {} unsorted and {} duplicate rows (first: {})",
               s.file.filename().string(), malformed, order.dropped_unsorted,
               order.dropped_duplicates, first_problem);
  }
  return Status::Ok();
}

// Differential-drive odometry on circular arcs: over one sample the wheels
// travel dl, dr, so the base moves ds = (dl + dr) / 2 along an arc turning
// dtheta = (dr - dl) / b. The chord of that arc has length
// ds * sin(dtheta/2) / (dtheta/2) and points along theta + dtheta/2, which is
// exact for constant wheel speeds within the sample (no Euler error).
Status KaistReader::integrateEncoder(Sensor& s) {
  const KaistEncoderParameters& p = *encoder_;
  const double left_per_tick = kPi * p.left_wheel_diameter / p.resolution;
  const double right_per_tick = kPi * p.right_wheel_diameter / p.resolution;
  std::ifstream in(s.file, std::ios::binary);
  if (!in) return Status::Error("kaist: cannot open '" + s.file.string() + "'");
  s.poses.reserve(s.rows.size());
  double x = 0.0, y = 0.0, theta = 0.0;
  std::int64_t prev_l = 0, prev_r = 0;
  std::string text;
  for (std::size_t k = 0; k < s.rows.size(); ++k) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(s.rows[k].offset));
    std::getline(in, text);
    const std::vector<std::string> f = splitCommaFields(text);
    std::int64_t l = 0, r = 0;
    if (f.size() != 3 || !parseInt64(f[1], &l) || !parseInt64(f[2], &r)) {
      return Status::Error("kaist: " + where(s.file, s.rows[k].line) +
                           "cannot re-read the row (file changed while opening?)");
    }
    if (k > 0) {
      const double dl = static_cast<double>(l - prev_l) * left_per_tick;
      const double dr = static_cast<double>(r - prev_r) * right_per_tick;
      const double ds = 0.5 * (dl + dr);
      const double dtheta = (dr - dl) / p.wheel_base;
      const double half = 0.5 * dtheta;
      const double chord = std::abs(half) < 1e-8 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
      x += ds * chord * std::cos(theta + half);
      y += ds * chord * std::sin(theta + half);
      theta = wrapAngle(theta + dtheta);
    }
    prev_l = l;
    prev_r = r;
    s.poses.push_back({x, y, theta});
  }
  return Status::Ok();
}

namespace {

// One line of data_stamp.csv: a stamp and the (lower-case) sensor token.
struct EventLine {
  Timestamp stamp;
  std::string token;
  std::uint64_t line;
};

// What the error policy dropped from data_stamp.csv; under kFail problem() is the error.
struct EventCounts {
  io::OrderPolicy policy = io::OrderPolicy::kFail;
  std::size_t malformed = 0, unsorted = 0, duplicates = 0, reordered = 0, missing = 0;
  std::string first_problem;

  Status problem(const std::string& message, std::size_t& counter) {
    if (policy == io::OrderPolicy::kFail) return Status::Error("kaist: " + message);
    if (first_problem.empty()) first_problem = message;
    ++counter;
    return Status::Ok();
  }
};

// The stamp,sensor_name lines of data_stamp.csv, in file order.
Status readEventLines(const fs::path& file, EventCounts& c, std::vector<EventLine>* raw) {
  auto lines = io::LineSource::open(file);
  if (!lines.ok()) return Status::Error("kaist: " + lines.error());
  const auto& tokens = eventTokens();
  return lines->forEach("kaist: ", [&](const std::string& text) {
    const std::uint64_t line = lines->lineNumber();
    if (isSkippable(trimBlanks(text))) return Status::Ok();
    const std::vector<std::string> f = splitCommaFields(text);
    std::int64_t ns = 0;
    std::string message;
    if (f.size() != 2) {
      message = where(file, line) +
                "expected 2 comma-separated fields (stamp,sensor_name), found " +
                std::to_string(f.size());
    } else if (!parseInt64(f[0], &ns)) {
      message = where(file, line) + "stamp '" + f[0] + "' is not an integer number of nanoseconds";
    } else {
      std::string token = f[1];
      std::transform(token.begin(), token.end(), token.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (tokens.count(token) == 0) {
        std::vector<std::string> known;
        for (const auto& [t, id] : tokens) known.push_back(t);
        const std::string guess = core::closestMatch(token, known);
        message = where(file, line) + "unknown sensor name '" + f[1] + "'" +
                  (guess.empty() ? "" : "; did you mean '" + guess + "'?");
      } else {
        raw->push_back({Timestamp(ns), token, line});
        return Status::Ok();
      }
    }
    return c.problem(message, c.malformed);
  });
}

// Stamps must not decrease; the same (stamp, sensor) twice is a duplicate.
Status orderEvents(const fs::path& file, EventCounts& c, std::vector<EventLine>& raw) {
  const auto& tokens = eventTokens();
  if (c.policy == io::OrderPolicy::kReorder) {
    std::vector<std::size_t> order(raw.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return raw[a].stamp < raw[b].stamp; });
    std::vector<EventLine> sorted;
    for (std::size_t k = 0; k < order.size(); ++k) {
      if (order[k] != k) ++c.reordered;
      sorted.push_back(raw[order[k]]);
    }
    raw = std::move(sorted);
  }
  std::vector<EventLine> kept;
  kept.reserve(raw.size());
  for (EventLine& r : raw) {
    bool dup = false;
    for (auto it = kept.rbegin(); it != kept.rend() && it->stamp == r.stamp; ++it) {
      if (tokens.at(it->token) == tokens.at(r.token)) dup = true;
    }
    if (dup) {
      if (Status s = c.problem(where(file, r.line) + "event '" + r.token + "' at stamp " +
                                   std::to_string(r.stamp.nanoseconds()) + " ns repeats",
                               c.duplicates);
          !s) {
        return s;
      }
      continue;
    }
    if (!kept.empty() && r.stamp < kept.back().stamp) {
      if (Status s =
              c.problem(where(file, r.line) + "stamp " + std::to_string(r.stamp.nanoseconds()) +
                            " ns is before the one at line " + std::to_string(kept.back().line) +
                            "; stamps must not decrease (error_policy: skip or reorder)",
                        c.unsorted);
          !s) {
        return s;
      }
      continue;
    }
    kept.push_back(std::move(r));
  }
  raw = std::move(kept);
  return Status::Ok();
}

}  // namespace

Status KaistReader::indexEvents(const fs::path& file, io::OrderPolicy policy) {
  EventCounts c;
  c.policy = policy;
  std::vector<EventLine> kept;
  if (Status s = readEventLines(file, c, &kept); !s) return s;
  if (Status s = orderEvents(file, c, kept); !s) return s;
  const auto& tokens = eventTokens();
  // Each event must name a row of its sensor's file.
  std::map<std::string, std::uint32_t> index_of;
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    index_of[sensors_[i].id] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::vector<bool>> used(sensors_.size());
  for (std::size_t i = 0; i < sensors_.size(); ++i) used[i].assign(sensors_[i].rows.size(), false);
  std::vector<core::StreamIndex::Entry> events;  // in the event file's order
  for (const EventLine& r : kept) {
    const std::string& id = tokens.at(r.token);
    const auto it = index_of.find(id);
    if (it == index_of.end()) {
      ++stats_.ignored_events;
      continue;
    }
    Sensor& s = sensors_[it->second];
    const auto row = std::lower_bound(s.rows.begin(), s.rows.end(), r.stamp,
                                      [](const Row& a, Timestamp t) { return a.stamp < t; });
    if (row == s.rows.end() || row->stamp != r.stamp) {
      if (std::binary_search(s.filtered.begin(), s.filtered.end(), r.stamp)) {
        ++stats_.vrs_not_fixed;
        continue;
      }
      if (Status st = c.problem(where(file, r.line) + "event '" + r.token + "' at stamp " +
                                    std::to_string(r.stamp.nanoseconds()) + " ns has no row in " +
                                    s.file.filename().string(),
                                c.missing);
          !st) {
        return st;
      }
      continue;
    }
    const auto k = static_cast<std::uint32_t>(row - s.rows.begin());
    used[it->second][k] = true;
    events.push_back({r.stamp, it->second, k});
  }
  for (const auto& u : used)
    stats_.unlisted_rows += static_cast<std::size_t>(std::count(u.begin(), u.end(), false));
  stats_.malformed_skipped += c.malformed;
  stats_.dropped_unsorted += c.unsorted;
  stats_.dropped_duplicates += c.duplicates;
  stats_.reordered += c.reordered;
  stats_.missing_rows += c.missing;
  stats_.elements = events.size();
  setStreamIndex(core::StreamIndex(sensors(), std::move(events)));
  if (c.malformed + c.unsorted + c.duplicates + c.missing > 0) {
    detail::logger("plugin.kaist")
        ->warn(
            "kaist: data_stamp.csv: dropped {} malformed, {} unsorted, {} duplicate events and "
            "{} without their row (first: {})",
            c.malformed, c.unsorted, c.duplicates, c.missing, c.first_problem);
  }
  return Status::Ok();
}

// ---- reading --------------------------------------------------------------------------

std::vector<std::string> KaistReader::sensors() const {
  std::vector<std::string> out;
  for (const Sensor& s : sensors_) out.push_back(s.id);
  return out;
}

std::optional<fs::path> KaistReader::groundTruthPath() const {
  std::error_code ec;
  const fs::path p = folder_ / "global_pose.csv";
  if (fs::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

core::Element KaistReader::indexedElement(const core::StreamIndex::Entry& entry) const {
  const Sensor& s = sensors_[entry.sensor];
  const Row& r = s.rows[entry.record];
  core::Element e;
  e.location.path = s.kind == Kind::kVelodyne
                        ? (s.bin_folder / (std::to_string(r.stamp.nanoseconds()) + ".bin")).string()
                        : s.file.string();
  e.location.byte_offset = r.offset;
  e.location.line = r.line;
  e.location.index = entry.record;
  return e;
}

Result<std::shared_ptr<const core::RawData>> KaistReader::parsePayload(Sensor& s, std::size_t row,
                                                                       const std::string& text,
                                                                       std::uint64_t line) const {
  const SensorSpec& spec = specOf(s.id);
  std::size_t fields = s.columns;
  Timestamp stamp;
  std::vector<double> v;
  if (Status st = parseRow(text, s.file, line, spec, &fields, &stamp, &v); !st) {
    return Status::Error("kaist: " + st.message() + " (file changed since it was opened?)");
  }
  if (stamp != s.rows[row].stamp) {
    return Status::Error("kaist: " + where(s.file, line) + "stamp " +
                         std::to_string(stamp.nanoseconds()) + " differs from the indexed " +
                         std::to_string(s.rows[row].stamp.nanoseconds()) +
                         " (file changed since it was opened?)");
  }
  switch (s.kind) {
    case Kind::kEncoder: {
      const auto& p = s.poses[row];
      return std::shared_ptr<const core::RawData>(std::make_shared<io::NumericRecord>(
          s.names, std::vector<double>{p[0], p[1], p[2], v[0], v[1]}));
    }
    case Kind::kImu: {
      auto imu = std::make_shared<core::ImuSample>();
      Eigen::Vector4d q(v[0], v[1], v[2], v[3]);
      imu->orientation_xyzw = q / q.norm();
      if (v.size() >= 16) {
        imu->angular_velocity = Eigen::Vector3d(v[7], v[8], v[9]);
        imu->linear_acceleration = Eigen::Vector3d(v[10], v[11], v[12]);
      }
      return std::shared_ptr<const core::RawData>(std::move(imu));
    }
    case Kind::kFog:
    case Kind::kAltimeter:
      return std::shared_ptr<const core::RawData>(std::make_shared<io::NumericRecord>(s.names, v));
    case Kind::kGps: {
      const Eigen::Vector3d enu = enu_->toEnu({v[0], v[1], v[2]});
      return std::shared_ptr<const core::RawData>(std::make_shared<io::NumericRecord>(
          s.names, std::vector<double>{enu.x(), enu.y(), enu.z(), std::sqrt(v[3]), std::sqrt(v[7]),
                                       std::sqrt(v[11]), v[0], v[1], v[2]}));
    }
    case Kind::kVrs: {
      // Columns after the stamp: 0 lat, 1 lon, 2 utm x, 3 utm y, 4 alt, 5 fix,
      // 6 sats, 7 hdop, 8 lat_std, 9 lon_std, 10 alt_std, ...
      const Eigen::Vector3d enu = enu_->toEnu({v[0], v[1], v[4]});
      return std::shared_ptr<const core::RawData>(std::make_shared<io::NumericRecord>(
          s.names, std::vector<double>{enu.x(), enu.y(), enu.z(), v[9], v[8], v[10], v[0], v[1],
                                       v[4], v[5], v[6], v[2], v[3]}));
    }
    case Kind::kVelodyne:
      break;
  }
  return Status::Error("kaist: internal: no payload for sensor '" + s.id + "'");
}

Result<std::shared_ptr<const core::RawData>> KaistReader::loadRaw(const core::Element& element) {
  Sensor* s = nullptr;
  for (Sensor& candidate : sensors_) {
    if (candidate.id == element.sensor) s = &candidate;
  }
  if (s == nullptr)
    return Status::Error("kaist: element of unknown sensor '" + element.sensor + "'");
  const std::size_t row = element.location.index;
  if (row == core::ElementLocation::kUnset || row >= s->rows.size() ||
      s->rows[row].stamp != element.stamp) {
    return Status::Error("kaist: element " + std::to_string(element.id) + " of '" + s->id +
                         "' has no valid location (" + element.location.toString() + ")");
  }

  if (s->kind == Kind::kVelodyne) {
    const fs::path bin = element.location.path;
    std::ifstream in(bin, std::ios::binary | std::ios::ate);
    if (!in) {
      return Status::Error("kaist: " + bin.string() + ": cannot open the scan (listed in " +
                           where(s->file, s->rows[row].line) + ")");
    }
    const auto size = static_cast<std::size_t>(in.tellg());
    if (size % 16 != 0) {
      return Status::Error("kaist: " + bin.string() + ": size " + std::to_string(size) +
                           " bytes is not a multiple of 16 (float32 x, y, z, intensity per point)");
    }
    std::vector<unsigned char> bytes(size);
    in.seekg(0);
    if (size > 0 &&
        !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
      return Status::Error("kaist: " + bin.string() + ": read error");
    }
    auto cloud = std::make_shared<core::PointCloud>();
    const std::size_t n = size / 16;
    cloud->points.reserve(n);
    cloud->intensity.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char* p = bytes.data() + 16 * i;
      cloud->points.emplace_back(floatLe(p), floatLe(p + 4), floatLe(p + 8));
      cloud->intensity.push_back(floatLe(p + 12));
    }
    cloud->width = static_cast<std::uint32_t>(n);
    cloud->height = 1;
    return std::shared_ptr<const core::RawData>(std::move(cloud));
  }

  if (!s->stream.is_open()) {
    s->stream.open(s->file, std::ios::binary);
    if (!s->stream) return Status::Error("kaist: cannot reopen '" + s->file.string() + "'");
  }
  s->stream.clear();
  s->stream.seekg(static_cast<std::streamoff>(s->rows[row].offset));
  std::string text;
  if (!s->stream || !std::getline(s->stream, text)) {
    return Status::Error("kaist: " + where(s->file, s->rows[row].line) + "cannot read the row");
  }
  return parsePayload(*s, row, text, s->rows[row].line);
}

Status registerKaistReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "kaist", detail::readerFactory(&KaistReader::optionsFrom, &KaistReader::open));
}

}  // namespace omnimapper::plugins
