// SimConfig: every rate, noise, bias, mount and size of `omnimapper simulate`,
// as plain structs with documented defaults, plus the table of parameters
// (paramTable) that the YAML loader, --noise-scale and the docs share.
//
// Units: SI and radians unless a name says otherwise (_deg, _hz, _s).
// Frames: mounts are T_base_sensor, base frame x forward, y left, z up.
// The YAML file (loadSimConfig) mirrors the sections:
//   laser2d: {range_sigma: 0.02, outlier_fraction: 0.01}
//   imu: {gyro_bias_z: 0.001}
// An unknown or misspelled key is an error naming the key and its line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/sim/ground_truth.h"
#include "omnimapper/sim/scenario.h"

namespace omnimapper::sim {

struct TimeOptions {
  double start_s = 1600000000.0;  ///< Unix time of the first sample (s), >= 0
  double gt_rate_hz = 100.0;      ///< base rate of every ground_truth.tum (Hz)
};

/// Wheel odometry: measured twist per step = true twist with a scale error,
/// a yaw-rate bias and white noise (docs/simulator.md, "Noise models").
struct OdometryOptions {
  double rate_hz = 50.0;
  double scale_error = 0.01;     ///< relative distance error (unitless): 0.01 = 1 % long
  double yaw_rate_bias = 0.002;  ///< rad/s heading drift
  double speed_sigma = 0.02;     ///< m/s, white noise on the speed of each step
  double yaw_rate_sigma = 0.01;  ///< rad/s, white noise on the yaw rate of each step
};

struct Laser2dOptions {
  double rate_hz = 10.0;
  double max_range = 30.0;          ///< m; no return is written as exactly this
  double range_sigma = 0.01;        ///< m
  double outlier_fraction = 0.005;  ///< share of beams with a short random range, [0, 1]
  double mount_x = 0.0;             ///< T_base_laser (m, m, m, rad)
  double mount_y = 0.0;
  double mount_z = 0.3;  ///< height of the scan plane above the base
  double mount_yaw = 0.0;
};

struct Lidar3dOptions {
  double rate_hz = 10.0;
  double azimuth_step_deg = 0.2;
  double max_range = 100.0;   ///< m
  double min_range = 0.5;     ///< m
  double range_sigma = 0.02;  ///< m
  int max_scans = 50;         ///< scans written, spread evenly over the run (0 = every scan)
  double mount_x = 0.8349;    ///< T_base_lidar, as KAIST's left VLP (level here)
  double mount_y = -0.0127;
  double mount_z = 1.7642;
  double mount_roll_deg = 0.0;
  double mount_pitch_deg = 0.0;
  double mount_yaw_deg = 0.0;
};

struct ImuOptions {
  double rate_hz = 100.0;
  double gyro_sigma = 0.002;   ///< rad/s per sample
  double accel_sigma = 0.02;   ///< m/s^2 per sample
  double gyro_bias_x = 0.001;  ///< rad/s, constant
  double gyro_bias_y = -0.0008;
  double gyro_bias_z = 0.0015;
  double accel_bias_x = 0.05;  ///< m/s^2, constant
  double accel_bias_y = -0.03;
  double accel_bias_z = 0.04;
  double orientation_sigma = 0.005;  ///< rad, white noise on the reported orientation
  double mag_sigma = 0.01;           ///< normalised field units
};

struct GpsOptions {
  double rate_hz = 5.0;
  double horizontal_sigma = 1.5;  ///< m, consumer GPS (gps.csv)
  double vertical_sigma = 3.0;
  double vrs_rate_hz = 10.0;
  double vrs_horizontal_sigma = 0.02;  ///< m, RTK (vrs_gps.csv)
  double vrs_vertical_sigma = 0.05;
  double origin_latitude_deg = 36.37;  ///< world origin (ENU) on the KAIST campus
  double origin_longitude_deg = 127.36;
  double origin_altitude = 60.0;  ///< m above the WGS84 ellipsoid
};

struct EncoderOptions {
  double rate_hz = 100.0;
  int resolution = 4096;            ///< ticks per wheel revolution
  double left_diameter = 0.623479;  ///< m (calibration/EncoderParameter.txt)
  double right_diameter = 0.622806;
  double wheel_base = 1.52439;  ///< m
};

struct RgbdOptions {
  double rate_hz = 30.0;
  double depth_offset_s = 0.012;  ///< depth stamp - colour stamp (s), |.| < 0.02
  int width = 640;                ///< the intrinsics scale with width / 640, height / 480
  int height = 480;
  int max_frames = 30;                 ///< frames written from the start (0 = the whole run)
  double depth_sigma_per_m2 = 0.0015;  ///< sigma_z = k z^2 (m), Kinect-like
  double min_depth = 0.4;              ///< m; nearer or farther is written as 0
  double max_depth = 8.0;              ///< m
  double accel_sigma = 0.05;           ///< m/s^2, accelerometer.txt
  double mount_x = 0.2;                ///< T_base_camera position (m); optical axis along base x
  double mount_y = 0.0;
  double mount_z = 1.0;
  double mount_pitch_deg = 10.0;  ///< downward tilt of the optical axis
};

struct SimConfig {
  std::string world = "office";
  std::vector<std::string> sensors = {"laser2d", "odometry"};
  std::uint64_t seed = 1;
  double noise_scale = 1.0;  ///< multiplies every noise and bias parameter (0 = exact data)
  ScenarioOptions scenario;
  TrajectoryOptions trajectory;
  TimeOptions time;
  OdometryOptions odometry;
  Laser2dOptions laser2d;
  Lidar3dOptions lidar3d;
  ImuOptions imu;
  GpsOptions gps;
  EncoderOptions encoder;
  RgbdOptions rgbd;
  /// A limit of the run, not a parameter of the simulated world (not in the
  /// parameter table): simulate() refuses to start when its estimate of the
  /// bytes it would write exceeds this many MiB (--max-output-mb). The logs
  /// are built in memory before they are written, so this bounds memory too.
  double max_output_mb = 1024.0;

  bool has(const std::string& sensor) const;
  /// Ranges of every parameter, the sensor names and the world name.
  core::Status validate() const;
  /// Multiplies every parameter marked as noise by noise_scale.
  SimConfig scaledNoise() const;
};

/// One numeric parameter of SimConfig, for YAML, --noise-scale and the docs.
struct ParamInfo {
  std::string key;  ///< "section.name"
  double* d = nullptr;
  int* i = nullptr;
  double lo, hi;  ///< closed valid range
  const char* unit;
  bool noise;  ///< scaled by noise_scale
  const char* help;
};
/// The table for `config`: the pointers point into *config and are valid as long as it lives.
/// Exactly one of d / i is set per entry. Order: as documented in docs/simulator.md.
std::vector<ParamInfo> paramTable(SimConfig* config);

/// The sensor names `--sensors` accepts.
const std::vector<std::string>& sensorNames();

/// Reads a YAML file over `config` (keys absent from the file keep their
/// values). Top-level keys: world, sensors, seed, noise_scale, and the sections.
core::Status loadSimConfig(const std::filesystem::path& path, SimConfig* config);

/// A Markdown table of every parameter with its default (docs/simulator.md).
std::string paramTableMarkdown();

/// The flags of `omnimapper simulate`, which override the --config file.
struct SimOverrides {
  std::string world;    ///< replaces `world` when not empty
  /// Comma-separated; replaces `sensors` when set (blanks and empty items
  /// skipped). Set but naming no sensor ("", ",") is an error, not the defaults.
  std::optional<std::string> sensors;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;  ///< trajectory.duration_s
  std::optional<double> noise_scale;
  std::optional<double> max_output_mb;  ///< SimConfig::max_output_mb
};

/// Applies `overrides` to `config`, then validates it (SimConfig::validate).
core::Status applyOverrides(const SimOverrides& overrides, SimConfig* config);

}  // namespace omnimapper::sim
