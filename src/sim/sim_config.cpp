// The parameter table is the single list of SimConfig's numbers: the YAML
// loader, validate(), --noise-scale and the documentation table all walk it,
// so a parameter added to a struct and to the table is handled everywhere.
#include "omnimapper/sim/sim_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace omnimapper::sim {

namespace {

constexpr double kInf = 1e300;

ParamInfo D(const char* key, double* v, double lo, double hi, const char* unit, bool noise,
            const char* help) {
  return ParamInfo{key, v, nullptr, lo, hi, unit, noise, help};
}
ParamInfo I(const char* key, int* v, double lo, double hi, const char* unit, const char* help) {
  return ParamInfo{key, nullptr, v, lo, hi, unit, false, help};
}

std::string lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? std::to_string(m.line + 1) : std::string("?");
}

std::string formatDefault(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

// The ground-truth motion: scenario, trajectory, time.
std::vector<ParamInfo> motionParams(SimConfig* c) {
  return {
    D("scenario.slope_x", &c->scenario.slope_x, -0.1, 0.1, "1", false,
      "campus ground grade dz/dx"),
    D("scenario.slope_y", &c->scenario.slope_y, -0.1, 0.1, "1", false,
      "campus ground grade dz/dy"),
    D("trajectory.control_rate_hz", &c->trajectory.control_rate_hz, 10, 10000, "Hz", false,
      "rate of the piecewise-linear speed / yaw-rate profile"),
    I("trajectory.laps", &c->trajectory.laps, 1, 1000, "1",
      "loops driven (when duration_s is 0)"),
    D("trajectory.duration_s", &c->trajectory.duration_s, 0, 86400, "s", false,
      "> 0: drive exactly this long, looping as needed (--duration)"),
    D("time.start_s", &c->time.start_s, 0, 4e9, "s", false, "Unix time of the first sample"),
    D("time.gt_rate_hz", &c->time.gt_rate_hz, 1, 1000, "Hz", false,
      "base rate of ground_truth.tum"),
  };
}

// The odometry sensor.
std::vector<ParamInfo> odometryParams(SimConfig* c) {
  return {
    D("odometry.rate_hz", &c->odometry.rate_hz, 1, 1000, "Hz", false, "ODOM / csv odometry rate"),
    D("odometry.scale_error", &c->odometry.scale_error, -0.5, 0.5, "1", true,
      "relative distance error"),
    D("odometry.yaw_rate_bias", &c->odometry.yaw_rate_bias, -1, 1, "rad/s", true,
      "heading drift"),
    D("odometry.speed_sigma", &c->odometry.speed_sigma, 0, 10, "m/s", true,
      "white speed noise per step"),
    D("odometry.yaw_rate_sigma", &c->odometry.yaw_rate_sigma, 0, 10, "rad/s", true,
      "white yaw-rate noise per step"),
  };
}

// The laser2d sensor.
std::vector<ParamInfo> laser2dParams(SimConfig* c) {
  return {
    D("laser2d.rate_hz", &c->laser2d.rate_hz, 0.1, 100, "Hz", false, "FLASER rate"),
    D("laser2d.max_range", &c->laser2d.max_range, 0.5, 1000, "m", false,
      "no return = exactly this"),
    D("laser2d.range_sigma", &c->laser2d.range_sigma, 0, 10, "m", true, "Gaussian range noise"),
    D("laser2d.outlier_fraction", &c->laser2d.outlier_fraction, 0, 1, "1", true,
      "share of beams replaced by a uniform short range"),
    D("laser2d.mount_x", &c->laser2d.mount_x, -10, 10, "m", false, "T_base_laser x"),
    D("laser2d.mount_y", &c->laser2d.mount_y, -10, 10, "m", false, "T_base_laser y"),
    D("laser2d.mount_z", &c->laser2d.mount_z, 0.01, 10, "m", false, "height of the scan plane"),
    D("laser2d.mount_yaw", &c->laser2d.mount_yaw, -M_PI, M_PI, "rad", false, "T_base_laser yaw"),
  };
}

// The lidar3d sensor.
std::vector<ParamInfo> lidar3dParams(SimConfig* c) {
  return {
    D("lidar3d.rate_hz", &c->lidar3d.rate_hz, 0.1, 100, "Hz", false, "scan rate"),
    D("lidar3d.azimuth_step_deg", &c->lidar3d.azimuth_step_deg, 0.05, 10, "deg", false,
      "azimuth resolution"),
    D("lidar3d.max_range", &c->lidar3d.max_range, 1, 1000, "m", false,
      "beams beyond are omitted"),
    D("lidar3d.min_range", &c->lidar3d.min_range, 0, 100, "m", false, "beams nearer are omitted"),
    D("lidar3d.range_sigma", &c->lidar3d.range_sigma, 0, 10, "m", true, "Gaussian range noise"),
    I("lidar3d.max_scans", &c->lidar3d.max_scans, 0, 1000000, "1",
      "scans written, spread evenly over the run (0 = all)"),
    D("lidar3d.mount_x", &c->lidar3d.mount_x, -10, 10, "m", false, "T_base_lidar x"),
    D("lidar3d.mount_y", &c->lidar3d.mount_y, -10, 10, "m", false, "T_base_lidar y"),
    D("lidar3d.mount_z", &c->lidar3d.mount_z, -10, 10, "m", false, "T_base_lidar z"),
    D("lidar3d.mount_roll_deg", &c->lidar3d.mount_roll_deg, -180, 180, "deg", false,
      "T_base_lidar roll"),
    D("lidar3d.mount_pitch_deg", &c->lidar3d.mount_pitch_deg, -90, 90, "deg", false,
      "T_base_lidar pitch"),
    D("lidar3d.mount_yaw_deg", &c->lidar3d.mount_yaw_deg, -180, 180, "deg", false,
      "T_base_lidar yaw"),
  };
}

// The imu sensor.
std::vector<ParamInfo> imuParams(SimConfig* c) {
  return {
    D("imu.rate_hz", &c->imu.rate_hz, 1, 2000, "Hz", false, "xsens_imu.csv rate"),
    D("imu.gyro_sigma", &c->imu.gyro_sigma, 0, 10, "rad/s", true, "white gyro noise per sample"),
    D("imu.accel_sigma", &c->imu.accel_sigma, 0, 10, "m/s^2", true,
      "white accelerometer noise per sample"),
    D("imu.gyro_bias_x", &c->imu.gyro_bias_x, -1, 1, "rad/s", true, "constant gyro bias x"),
    D("imu.gyro_bias_y", &c->imu.gyro_bias_y, -1, 1, "rad/s", true, "constant gyro bias y"),
    D("imu.gyro_bias_z", &c->imu.gyro_bias_z, -1, 1, "rad/s", true, "constant gyro bias z"),
    D("imu.accel_bias_x", &c->imu.accel_bias_x, -10, 10, "m/s^2", true,
      "constant accelerometer bias x"),
    D("imu.accel_bias_y", &c->imu.accel_bias_y, -10, 10, "m/s^2", true,
      "constant accelerometer bias y"),
    D("imu.accel_bias_z", &c->imu.accel_bias_z, -10, 10, "m/s^2", true,
      "constant accelerometer bias z"),
    D("imu.orientation_sigma", &c->imu.orientation_sigma, 0, 1, "rad", true,
      "noise of the reported orientation"),
    D("imu.mag_sigma", &c->imu.mag_sigma, 0, 1, "1", true,
      "magnetometer noise (normalised field)"),
  };
}

// The gps sensor.
std::vector<ParamInfo> gpsParams(SimConfig* c) {
  return {
    D("gps.rate_hz", &c->gps.rate_hz, 0.1, 100, "Hz", false, "gps.csv rate"),
    D("gps.horizontal_sigma", &c->gps.horizontal_sigma, 0, 100, "m", true,
      "gps.csv east/north noise"),
    D("gps.vertical_sigma", &c->gps.vertical_sigma, 0, 100, "m", true, "gps.csv up noise"),
    D("gps.vrs_rate_hz", &c->gps.vrs_rate_hz, 0.1, 100, "Hz", false, "vrs_gps.csv rate"),
    D("gps.vrs_horizontal_sigma", &c->gps.vrs_horizontal_sigma, 0, 10, "m", true,
      "vrs_gps.csv east/north noise"),
    D("gps.vrs_vertical_sigma", &c->gps.vrs_vertical_sigma, 0, 10, "m", true,
      "vrs_gps.csv up noise"),
    D("gps.origin_latitude_deg", &c->gps.origin_latitude_deg, -80, 84, "deg", false,
      "world origin latitude"),
    D("gps.origin_longitude_deg", &c->gps.origin_longitude_deg, -180, 180, "deg", false,
      "world origin longitude"),
    D("gps.origin_altitude", &c->gps.origin_altitude, -1000, 10000, "m", false,
      "world origin altitude (WGS84)"),
  };
}

// The wheel encoders.
std::vector<ParamInfo> encoderParams(SimConfig* c) {
  return {
    D("encoder.rate_hz", &c->encoder.rate_hz, 1, 2000, "Hz", false, "encoder.csv rate"),
    I("encoder.resolution", &c->encoder.resolution, 1, 1000000, "ticks/rev",
      "encoder resolution"),
    D("encoder.left_diameter", &c->encoder.left_diameter, 0.05, 5, "m", false,
      "left wheel diameter"),
    D("encoder.right_diameter", &c->encoder.right_diameter, 0.05, 5, "m", false,
      "right wheel diameter"),
    D("encoder.wheel_base", &c->encoder.wheel_base, 0.1, 10, "m", false,
      "distance between the wheels"),
  };
}

// The rgbd sensor.
std::vector<ParamInfo> rgbdParams(SimConfig* c) {
  return {
    D("rgbd.rate_hz", &c->rgbd.rate_hz, 0.1, 100, "Hz", false, "colour and depth frame rate"),
    D("rgbd.depth_offset_s", &c->rgbd.depth_offset_s, -0.019, 0.019, "s", false,
      "depth stamp - colour stamp"),
    I("rgbd.width", &c->rgbd.width, 16, 640, "px",
      "image width (intrinsics scale with width / 640)"),
    I("rgbd.height", &c->rgbd.height, 12, 480, "px",
      "image height (intrinsics scale with height / 480)"),
    I("rgbd.max_frames", &c->rgbd.max_frames, 0, 1000000, "1",
      "frames written from the start (0 = all)"),
    D("rgbd.depth_sigma_per_m2", &c->rgbd.depth_sigma_per_m2, 0, 1, "1/m", true,
      "depth noise sigma = k z^2"),
    D("rgbd.min_depth", &c->rgbd.min_depth, 0, 10, "m", false, "nearer depths are written as 0"),
    D("rgbd.max_depth", &c->rgbd.max_depth, 0.5, 13, "m", false,
      "farther depths are written as 0"),
    D("rgbd.accel_sigma", &c->rgbd.accel_sigma, 0, 10, "m/s^2", true, "accelerometer.txt noise"),
    D("rgbd.mount_x", &c->rgbd.mount_x, -10, 10, "m", false, "T_base_camera x"),
    D("rgbd.mount_y", &c->rgbd.mount_y, -10, 10, "m", false, "T_base_camera y"),
    D("rgbd.mount_z", &c->rgbd.mount_z, 0.05, 10, "m", false, "T_base_camera z"),
    D("rgbd.mount_pitch_deg", &c->rgbd.mount_pitch_deg, -80, 80, "deg", false,
      "downward tilt of the camera"),
  };
}

// The range error of validate() and of the YAML loader.
core::Status outOfRange(const std::string& prefix, const ParamInfo& p, double v) {
  return core::Status::Error(prefix + p.key + " = " + formatDefault(v) + " is outside [" +
                             formatDefault(p.lo) + ", " + formatDefault(p.hi) + "] " + p.unit);
}

bool inRange(const ParamInfo& p, double v) { return std::isfinite(v) && v >= p.lo && v <= p.hi; }

// "laser2d,odometry" or a YAML sequence.
std::vector<std::string> sensorList(const YAML::Node& value) {
  std::vector<std::string> sensors;
  if (value.IsSequence()) {
    for (const auto& s : value) {
      sensors.push_back(s.as<std::string>());
    }
    return sensors;
  }
  std::stringstream ss(value.as<std::string>());
  std::string item;
  while (std::getline(ss, item, ',')) {
    sensors.push_back(item);
  }
  return sensors;
}

// One `section: {name: number}` entry, checked against the table.
core::Status loadParam(const std::string& at, const ParamInfo& p, const YAML::Node& value) {
  double v;
  try {
    v = value.as<double>();
  } catch (const YAML::Exception&) {
    return core::Status::Error(at + p.key + ": expected a number");
  }
  if (!inRange(p, v)) {
    return outOfRange(at, p, v);
  }
  if (p.d) {
    *p.d = v;
  } else {
    if (v != std::floor(v)) {
      return core::Status::Error(at + p.key + ": expected an integer");
    }
    *p.i = static_cast<int>(v);
  }
  return core::Status::Ok();
}

core::Status loadTopLevelKey(const std::string& file, const YAML::Node& key_node,
                             const YAML::Node& value,
                             const std::map<std::string, const ParamInfo*>& by_key,
                             SimConfig* config) {
  const std::string key = key_node.as<std::string>();
  if (key == "world") {
    config->world = value.as<std::string>();
  } else if (key == "sensors") {
    config->sensors = sensorList(value);
  } else if (key == "seed") {
    config->seed = value.as<std::uint64_t>();
  } else if (key == "noise_scale") {
    config->noise_scale = value.as<double>();
  } else if (value.IsMap()) {
    for (const auto& inner : value) {
      const std::string full = key + "." + inner.first.as<std::string>();
      const std::string at = file + ":" + lineOf(inner.first) + ": ";
      auto it = by_key.find(full);
      if (it == by_key.end()) {
        return core::Status::Error(at + "unknown key '" + full + "'");
      }
      if (core::Status s = loadParam(at, *it->second, inner.second); !s.ok()) {
        return s;
      }
    }
  } else {
    return core::Status::Error(
        file + ":" + lineOf(key_node) + ": unknown key '" + key +
        "' (known: world, sensors, seed, noise_scale and the sections "
        "scenario, trajectory, time, odometry, laser2d, lidar3d, imu, gps, "
        "encoder, rgbd)");
  }
  return core::Status::Ok();
}

}  // namespace

const std::vector<std::string>& sensorNames() {
  static const std::vector<std::string> names = {"laser2d", "odometry", "lidar3d",
                                                 "imu",     "gps",      "rgbd"};
  return names;
}

bool SimConfig::has(const std::string& sensor) const {
  return std::find(sensors.begin(), sensors.end(), sensor) != sensors.end();
}

std::vector<ParamInfo> paramTable(SimConfig* c) {
  std::vector<ParamInfo> table;
  for (auto section : {motionParams, odometryParams, laser2dParams, lidar3dParams, imuParams,
                       gpsParams, encoderParams, rgbdParams}) {
    std::vector<ParamInfo> part = section(c);
    table.insert(table.end(), part.begin(), part.end());
  }
  return table;
}

core::Status SimConfig::validate() const {
  if (std::find(scenarioNames().begin(), scenarioNames().end(), world) == scenarioNames().end()) {
    return core::Status::Error("unknown world '" + world + "' (known: office, corridor, campus)");
  }
  if (sensors.empty()) {
    return core::Status::Error(
        "no sensors given (known: laser2d, odometry, lidar3d, imu, gps, rgbd)");
  }
  for (const std::string& s : sensors) {
    if (std::find(sensorNames().begin(), sensorNames().end(), s) == sensorNames().end()) {
      return core::Status::Error("unknown sensor '" + s +
                                 "' (known: laser2d, odometry, lidar3d, imu, gps, rgbd)");
    }
  }
  if (!(noise_scale >= 0.0 && noise_scale <= 100.0)) {
    return core::Status::Error("noise_scale must be in [0, 100]");
  }
  if (!(max_output_mb >= 1.0 && max_output_mb <= 1e7)) {
    return core::Status::Error("max_output_mb must be in [1, 1e7] MiB");
  }
  SimConfig copy = *this;
  for (const ParamInfo& p : paramTable(&copy)) {
    const double v = p.d ? *p.d : static_cast<double>(*p.i);
    if (!inRange(p, v)) {
      return outOfRange("", p, v);
    }
  }
  if (lidar3d.min_range >= lidar3d.max_range) {
    return core::Status::Error("lidar3d.min_range must be < max_range");
  }
  if (rgbd.min_depth >= rgbd.max_depth) {
    return core::Status::Error("rgbd.min_depth must be < max_depth");
  }
  return core::Status::Ok();
}

SimConfig SimConfig::scaledNoise() const {
  SimConfig out = *this;
  for (const ParamInfo& p : paramTable(&out)) {
    if (p.noise && p.d) {
      *p.d *= noise_scale;
    }
  }
  out.laser2d.outlier_fraction = std::min(1.0, out.laser2d.outlier_fraction);
  return out;
}

core::Status loadSimConfig(const std::filesystem::path& path, SimConfig* config) {
  const std::string file = path.string();
  // yaml-cpp reports errors by exceptions; they stop here.
  try {
    const YAML::Node root = YAML::LoadFile(file);
    if (root.IsNull()) {
      return core::Status::Ok();
    }
    if (!root.IsMap()) {
      return core::Status::Error(file + ": expected a mapping at the top level");
    }
    const std::vector<ParamInfo> table = paramTable(config);
    std::map<std::string, const ParamInfo*> by_key;
    for (const ParamInfo& p : table) {
      by_key[p.key] = &p;
    }
    for (const auto& kv : root) {
      if (core::Status s = loadTopLevelKey(file, kv.first, kv.second, by_key, config); !s.ok()) {
        return s;
      }
    }
  } catch (const YAML::Exception& e) {
    return core::Status::Error(file + ": " + e.what());
  }
  return core::Status::Ok();
}

std::string paramTableMarkdown() {
  SimConfig defaults;
  std::string out = "| key | default | unit | noise | meaning |\n|---|---|---|---|---|\n";
  for (const ParamInfo& p : paramTable(&defaults)) {
    const double v = p.d ? *p.d : static_cast<double>(*p.i);
    out += "| `" + p.key + "` | " + formatDefault(v) + " | " + p.unit + " | " +
           (p.noise ? "yes" : "") + " | " + p.help + " |\n";
  }
  return out;
}

core::Status applyOverrides(const SimOverrides& o, SimConfig* config) {
  if (!o.world.empty()) {
    config->world = o.world;
  }
  if (o.sensors) {
    config->sensors.clear();
    std::stringstream ss(*o.sensors);
    std::string item;
    while (std::getline(ss, item, ',')) {
      item.erase(0, item.find_first_not_of(" \t"));
      item.erase(item.find_last_not_of(" \t") + 1);
      if (!item.empty()) {
        config->sensors.push_back(item);
      }
    }
    if (config->sensors.empty()) {
      return core::Status::Error("--sensors '" + *o.sensors +
                                 "' names no sensor; expected a comma-separated list of laser2d, "
                                 "odometry, lidar3d, imu, gps, rgbd");
    }
  }
  if (o.seed) {
    config->seed = *o.seed;
  }
  if (o.duration_s) {
    config->trajectory.duration_s = *o.duration_s;
  }
  if (o.noise_scale) {
    config->noise_scale = *o.noise_scale;
  }
  if (o.max_output_mb) {
    config->max_output_mb = *o.max_output_mb;
  }
  return config->validate();
}

}  // namespace omnimapper::sim
