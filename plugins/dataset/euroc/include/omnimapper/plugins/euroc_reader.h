// EurocReader ("euroc"): a DatasetReader over the inertial part of one EuRoC
// MAV sequence (Burri et al., IJRR 2016), ASL CSV layout:
//   <seq>/mav0/imu0/data.csv      timestamp [ns], w_x, w_y, w_z [rad/s], a_x, a_y, a_z [m/s^2]
//   <seq>/mav0/imu0/sensor.yaml   optional: T_BS (4x4, row-major), rate_hz, noise densities
//   <seq>/mav0/state_groundtruth_estimate0/data.csv  or  <seq>/mav0/gt0/data.csv
//                                 timestamp [ns], p xyz [m], q wxyz, v xyz [m/s],
//                                 b_w xyz [rad/s], b_a xyz [m/s^2] (17 columns)
// `path` may name <seq> or <seq>/mav0. A '#' line is a header/comment;
// blank lines are ignored.
//
// Sensors: "imu", one core::ImuSample per row of imu0/data.csv, in the IMU
// frame (angular_velocity and linear_acceleration set, no orientation).
// Element ids are the row positions after the order policy; the location
// names the file, line and row index. Stamps are the integer nanoseconds,
// read exactly.
//
// Ground truth (optional; state_groundtruth_estimate0 is preferred to gt0
// when both exist): the body pose T_world_body, the velocity and the IMU
// biases of each row (groundTruthStates(), nearestGroundTruth()), for evaluation
// and initialisation. groundTruthPath() returns that CSV: io::readTrajectory
// reads EuRoC ground truth (format euroc), so `run` and `compare` use it.
//
// Bad input (the IMU file; the ground-truth file is always strict):
//   error_policy fail (default): a malformed row (wrong column count, a
//     non-numeric or non-finite value), a stamp not after the previous one,
//     or a sample beyond the saturation limits is an error "<file>:<line>: ...";
//   skip: such rows are dropped and counted (stats());
//   reorder: malformed rows dropped, rows sorted by stamp, duplicates dropped.
// Gaps between samples are not errors; stats().max_gap_s reports the largest
// and consumers decide (a preintegration should not bridge a gap over ~1 s).
// Ground-truth errors (wrong column count, non-finite numbers, a quaternion
// with |norm - 1| > 0.01, unsorted stamps) fail open() naming file and line.
//
// Memory: both files are parsed into memory at open() (64 bytes a sample;
// a full EuRoC sequence is a few MB). Not thread-safe; the run loop owns it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/graph/imu_preintegration.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins {

struct EurocOptions {
  /// The sequence folder (holding mav0/) or mav0 itself.
  std::filesystem::path folder;
  io::OrderPolicy error_policy = io::OrderPolicy::kFail;
  /// Saturation limits of |w| per axis (rad/s) and |a| per axis (m/s^2);
  /// a sample at or beyond one is bad input (error_policy). 0 disables the check.
  double gyro_saturation = 0.0;
  double accel_saturation = 0.0;

  core::Status validate() const;
};

/// One ground-truth row.
struct EurocGroundTruthState {
  core::Timestamp stamp;
  core::Pose3 T_world_body;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, world frame
  core::ImuBias bias;                                  ///< IMU frame
};

/// imu0/sensor.yaml, when present.
struct EurocImuCalibration {
  core::Pose3 T_body_imu;  ///< T_BS
  double rate_hz = 0.0;
  double gyro_noise_density = 0.0;   ///< rad/s/sqrt(Hz)
  double gyro_random_walk = 0.0;     ///< rad/s^2/sqrt(Hz)
  double accel_noise_density = 0.0;  ///< m/s^2/sqrt(Hz)
  double accel_random_walk = 0.0;    ///< m/s^3/sqrt(Hz)
};

/// The drop counts (io::RecordDropCounts) and what this reader adds.
struct EurocStats : io::RecordDropCounts {
  std::size_t samples = 0;            ///< IMU rows kept (the element count)
  std::size_t saturated_skipped = 0;  ///< saturated rows dropped (skip/reorder)
  double max_gap_s = 0.0;             ///< largest time between kept samples
};

class EurocReader : public core::DatasetReader {
 public:
  /// Reads the IMU file, the ground truth and sensor.yaml when present.
  /// Errors: no mav0/imu0/data.csv, an empty IMU file, and bad rows as the
  /// header comment says.
  static core::Result<std::unique_ptr<EurocReader>> open(const EurocOptions& options);
  /// Options from reader parameters: path, error_policy, gyro_saturation,
  /// accel_saturation (docs/imu.md).
  static core::Result<EurocOptions> optionsFrom(const core::ParameterMap& params);

  std::vector<std::string> sensors() const override { return {"imu"}; }
  /// {"imu": T_BS} when imu0/sensor.yaml exists.
  std::map<std::string, core::Pose3> sensorExtrinsics() const override;
  /// The ground-truth CSV, when there is one.
  std::optional<std::filesystem::path> groundTruthPath() const override { return gt_path_; }

  std::size_t numElements() const { return samples_.size(); }
  core::TimeRange timeSpan() const;
  std::optional<core::DatasetExtent> extent() const override {
    return core::DatasetExtent{numElements(), timeSpan()};
  }

  const EurocStats& stats() const { return stats_; }
  /// Every ground-truth row, by stamp (empty without a ground-truth file).
  const std::vector<EurocGroundTruthState>& groundTruthStates() const { return gt_; }
  /// The row nearest to `t` when within `tolerance_s` seconds, else nullopt.
  std::optional<EurocGroundTruthState> nearestGroundTruth(core::Timestamp t,
                                                          double tolerance_s) const;
  const std::optional<EurocImuCalibration>& imuCalibration() const { return calibration_; }

 protected:
  core::Result<std::optional<core::Element>> readNext() override;
  core::Result<std::optional<core::Element>> readNext(const std::string& sensor) override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  struct Sample {
    core::Timestamp stamp;
    std::uint32_t line = 0;
    Eigen::Vector3d gyro;
    Eigen::Vector3d accel;
  };

  EurocReader() = default;
  core::Element makeElement(std::size_t index) const;

  std::filesystem::path imu_path_;
  std::optional<std::filesystem::path> gt_path_;
  /// Reads imu0/data.csv into samples_ under options.error_policy (counts in stats_).
  core::Status readImu(const std::filesystem::path& imu_file, const EurocOptions& options);
  /// Logs what readImu dropped, once.
  void warnDropped(const io::OrderCounts& counts) const;

  std::vector<Sample> samples_;
  std::vector<EurocGroundTruthState> gt_;
  std::optional<EurocImuCalibration> calibration_;
  std::size_t cursor_ = 0;
  std::size_t sensor_cursor_ = 0;
  EurocStats stats_;
};

/// Parses an ASL sensor.yaml's T_BS, rate_hz and the four noise densities
/// (missing noise keys stay 0). Error naming the file when T_BS is missing or
/// not a rigid transform (rotation within 1e-3).
core::Result<EurocImuCalibration> readEurocImuCalibration(const std::filesystem::path& file);

/// Reads an ASL ground-truth CSV (mav0/gt0/data.csv or
/// state_groundtruth_estimate0/data.csv: t [ns], p xyz, q wxyz, v xyz, b_w xyz,
/// b_a xyz), sorted by stamp. Errors name file and line: the column count,
/// non-finite numbers, |q| off 1 by more than 0.01, unsorted stamps.
core::Result<std::vector<EurocGroundTruthState>> readEurocGroundTruth(
    const std::filesystem::path& file);

/// Registers "euroc" as a dataset reader. Error when already registered.
core::Status registerEurocReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
