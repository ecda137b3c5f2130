// OdometryPlugin ("odometry"): wheel odometry (or any odometry log) as a
// continuous pose source. It keeps the log's samples as poses T_odom_sensor(t)
// and answers relativePose(t0, t1) by geodesic interpolation between the
// samples that bracket each stamp (core::interpolate: exact for motion at
// constant twist between samples), mapped into the base frame with the
// sensor's extrinsic. See docs/plugins/odometry.md.
//
// Input, one record per sample (io::NumericRecord columns, looked up by name):
//   pose, 2D      x, y, theta                 (metres, radians)
//   pose, 3D      x, y, z, qx, qy, qz, qw
//   velocity, 2D  v, omega                    (forward speed m/s, yaw rate rad/s)
//   velocity, 3D  vx, vy, vz, wx, wy, wz      (body-frame twist, m/s and rad/s)
// Velocities are integrated with the twist held from one sample to the next
// (zero-order hold), so the log must hold at least two samples to answer.
// The samples come either from the dataset (elements of the subscribed
// sensors, fed to process()) or from a CSV file read when the plugin is made
// (`file`; every sample is known, so a stamp past the end is "never").
//
// Covariance (random walk, so that splitting an interval splits the
// variance exactly and pose splicing counts nothing twice): over an interval
// with path length d (m), accumulated absolute rotation a (rad) and duration
// dt (s),
//   var_translation = tm^2 d + ts^2 dt          (x and y, and z in 3D)
//   var_rotation    = rr^2 a + rm^2 d + rs^2 dt (theta; the quaternion-vector
//                                               error of 3D factors is half
//                                               the angle, so a quarter of it)
// with tm = translation_sigma_per_metre, ts = translation_sigma_per_second,
// rr = rotation_sigma_per_radian, rm = rotation_sigma_per_metre,
// rs = rotation_sigma_per_second.
//
// Answers: Never for t0 before the first sample or an interval containing a
// gap longer than max_gap_s; NotYetAvailable for t1 past the last sample
// while more samples may come (element mode); Never past the end in file mode.
//
// Poses: with pose_period_s > 0 the plugin also asks the Mapper for a pose
// every pose_period_s seconds of odometry (a keyframe trajectory without any
// other sensor). In file mode those poses are all created in start().
//
// Thread-safety: relativePose() may run concurrently with process() (one
// mutex guards the samples; it is never held while calling the Mapper).
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/plugin/pose_plugin.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::io {
class NumericRecord;
}

namespace omnimapper::plugins {

/// Noise densities of the odometry (see the file comment). All >= 0, and
/// at least one translation and one rotation term > 0.
struct OdometryNoise {
  double translation_sigma_per_metre = 0.05;    ///< m after 1 m travelled
  double translation_sigma_per_second = 0.001;  ///< m after 1 s
  double rotation_sigma_per_radian = 0.05;      ///< rad after 1 rad turned
  double rotation_sigma_per_metre = 0.01;       ///< rad after 1 m travelled
  double rotation_sigma_per_second = 0.001;     ///< rad after 1 s

  core::Status validate() const;
};

struct OdometryOptions {
  enum class Input { kAuto, kPose, kVelocity };

  /// Sensor ids whose elements carry the samples (element mode).
  std::vector<std::string> sensors;
  /// A CSV log (header t,x,y,theta ...; see io::CsvLogReader) read at
  /// creation instead (file mode). Relative to the working directory.
  std::filesystem::path file;
  /// The sensor whose extrinsic T_base_sensor applies (default: the first of
  /// `sensors`, or none in file mode: the log is the base's motion).
  std::string frame_sensor;
  /// Which columns to read; kAuto picks pose columns when present, else velocity.
  Input input = Input::kAuto;
  OdometryNoise noise;
  /// Longest gap between samples an interval may span, seconds; 0: no limit.
  double max_gap_s = 0.0;
  /// Ask the Mapper for a pose every this many seconds of odometry; 0: never.
  double pose_period_s = 0.0;

  core::Status validate() const;
};

class OdometryPlugin : public core::PosePlugin {
 public:
  /// File mode reads the whole log here; the error names file and line.
  static core::Result<std::unique_ptr<OdometryPlugin>> create(std::string name,
                                                              const OdometryOptions& options);
  /// Options from plugin parameters (keys as in docs/plugins/odometry.md).
  static core::Result<OdometryOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/odometry.md holds schema().table()).
  static const core::ParamSchema<OdometryOptions>& schema();

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return options_.sensors; }
  core::Status start(core::MapperContext& context) override;
  /// One sample; error for a record without the needed columns or a stamp
  /// not after the previous sample.
  core::Status process(const core::Element& element) override;
  core::RelativeMotion relativePose(core::Timestamp t0, core::Timestamp t1) const override;
  /// Drops the samples before t (keeping the last one at or before t), in
  /// bulk once they are at least half of the buffer and 1024 or more, so a
  /// fixed-lag run holds O(lag) samples and the cost stays amortised O(1).
  void forgetBefore(core::Timestamp t) override;

  /// Adds one pose sample T_odom_sensor (for tests and programs that feed
  /// odometry directly). Error when t is not after the last sample.
  core::Status addPose(core::Timestamp t, const core::Pose3& T_odom_sensor);
  /// Adds one twist sample (body frame: linear m/s, angular rad/s).
  core::Status addTwist(core::Timestamp t, const Eigen::Vector3d& linear,
                        const Eigen::Vector3d& angular);
  /// Samples held (after forgetBefore, the retained ones).
  std::size_t numSamples() const;
  /// The interpolated T_odom_sensor at t; nullopt outside the samples.
  std::optional<core::Pose3> poseAt(core::Timestamp t) const;

 private:
  using Input = OdometryOptions::Input;
  struct Sample {
    core::Timestamp t;
    core::Pose3 pose;       ///< T_odom_sensor
    double distance = 0.0;  ///< cumulative path length, m
    double rotation = 0.0;  ///< cumulative absolute rotation, rad
  };
  struct Twist {
    core::Timestamp t;
    Eigen::Vector3d linear;
    Eigen::Vector3d angular;
  };

  OdometryPlugin(std::string name, const OdometryOptions& options)
      : name_(std::move(name)), options_(options) {}
  core::Status addRecord(core::Timestamp t, const io::NumericRecord& record);
  core::Status addPoseLocked(core::Timestamp t, const core::Pose3& pose);
  core::Status loadFile();
  // Index of the last sample with stamp <= t (requires a sample <= t).
  std::size_t lowerSample(core::Timestamp t) const;
  Sample sampleAt(core::Timestamp t) const;
  /// Fills the samples at t0 and t1; or returns the answer when the samples
  /// cannot cover [t0, t1] (before the first, past the last, a long gap).
  std::optional<core::RelativeMotion> bracket(core::Timestamp t0, core::Timestamp t1, Sample* s0,
                                              Sample* s1) const;
  bool hasExtrinsic() const;
  /// The answer in 2D / 3D from the sensor motion and its variances, mapped
  /// into the base frame with frame_sensor's extrinsic when it has one.
  core::RelativeMotion answer2(const core::Pose3& T_s0_s1, double var_t, double var_r,
                               core::Timestamp t0, core::Timestamp t1) const;
  core::RelativeMotion answer3(const core::Pose3& T_s0_s1, double var_t, double var_r,
                               core::Timestamp t0, core::Timestamp t1) const;
  void maybeCreatePose(core::Timestamp t);

  const std::string name_;
  const OdometryOptions options_;
  core::MapperContext* context_ = nullptr;
  bool complete_ = false;  ///< file mode: every sample is known
  std::optional<core::Timestamp> last_pose_time_;

  mutable std::mutex mutex_;
  std::vector<Sample> samples_;
  std::optional<Twist> last_twist_;
  Input resolved_input_ = Input::kAuto;
  int log_dimension_ = 3;  ///< 2 for planar columns; answers use the Mapper's when started
  int dimension_ = 0;      ///< the Mapper's, set in start()
};

/// Registers "odometry" as a pose plugin. Error when already registered.
core::Status registerOdometryPlugin(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
