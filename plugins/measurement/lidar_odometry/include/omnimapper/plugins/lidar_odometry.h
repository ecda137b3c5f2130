// lidar_odometry: 3D lidar odometry after KISS-ICP (see
// lidar_odometry_pipeline.h) as a plugin, in two roles:
//
//   type lidar_odometry           a continuous pose source (PosePlugin). It
//                                 creates a pose at every keyframe scan
//                                 (getSymbolAtTime) and answers the mapper's
//                                 relativePose(t0, t1) for any interval its
//                                 scans cover, interpolating between scans, so
//                                 poses made by other plugins (GPS, loops) stay
//                                 connected.
//   type lidar_odometry_between   a measurement plugin: one BetweenPose3 factor
//                                 per pair of consecutive keyframes, with the
//                                 same noise model. Use it when another pose
//                                 source (wheel odometry, IMU) connects the
//                                 chain and the lidar should add to it.
//
// Input: core::PointCloud elements (lidar frame, metres), one per sweep, in
// time order. The extrinsic T_base_lidar comes from the config's sensor
// frames (identity when none is given); poses are of the base.
//
// Noise of a relative motion over path length d (m) and rotation a (rad):
//   var_t = max(min_sigma_translation^2, translation_sigma_per_metre^2 * d)
//   var_r = max(min_sigma_rotation^2, rotation_sigma_per_metre^2 * d + rotation_sigma_per_radian^2
//   * a)
// (a random walk in distance, as for wheel odometry; KISS-ICP itself gives no
// covariance, and the scan-to-map ICP covariance is far too optimistic for
// chained scans).
//
// Keyframe clouds (voxelised at map_voxel) are attached to their poses for
// map outputs (pointcloud_map) when attach_clouds is on.
//
// Threads: process() on the run loop; relativePose() from any thread (mutex).
// A scan that cannot be registered (too few points) is counted and skipped;
// the next scan is predicted with the constant-velocity model.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/plugin/pose_plugin.h"
#include "omnimapper/plugins/lidar_odometry_pipeline.h"

namespace omnimapper::plugins {

struct LidarOdometryOptions {
  std::vector<std::string> sensors;  ///< point-cloud sensor ids (one lidar)
  LidarOdometryPipelineOptions pipeline;
  /// A new keyframe (pose) when the lidar moved this far / turned this much
  /// since the last one (m, rad); 0 and 0: every scan.
  double keyframe_distance = 0.0;
  double keyframe_angle = 0.0;
  double translation_sigma_per_metre = 0.02;  ///< m / sqrt(m)
  double rotation_sigma_per_metre = 0.001;    ///< rad / sqrt(m)
  double rotation_sigma_per_radian = 0.01;    ///< rad / sqrt(rad)
  double min_sigma_translation = 0.005;       ///< m
  double min_sigma_rotation = 0.0005;         ///< rad
  bool attach_clouds = true;
  double map_voxel = 0.25;  ///< m, > 0: voxel of the attached keyframe clouds

  core::Status validate() const;
  static const core::ParamSchema<LidarOdometryOptions>& schema();
};

/// Counters for the run summary and tests.
struct LidarOdometryStats {
  std::size_t scans = 0;
  std::size_t keyframes = 0;
  std::size_t failures = 0;     ///< scans that could not be registered
  double registration_s = 0.0;  ///< CPU time of the calling thread in the pipeline (s)
  /// The pipeline's stages summed over the registered scans (s); stop()
  /// logs them per scan at info level.
  LidarOdometryStageTimes stages;
  double attach_s = 0.0;  ///< thinning and attaching the keyframe clouds (s)
};

class LidarOdometryPlugin : public core::PosePlugin {
 public:
  static core::Result<std::unique_ptr<LidarOdometryPlugin>> create(
      std::string name, const LidarOdometryOptions& options);
  static core::Result<LidarOdometryOptions> optionsFrom(const core::ParameterMap& params);

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return options_.sensors; }
  core::Status start(core::MapperContext& mapper) override;
  core::Status process(const core::Element& element) override;
  core::RelativeMotion relativePose(core::Timestamp t0, core::Timestamp t1) const override;
  void stop() override;

  /// Called for each new keyframe after its pose exists (the between role).
  using KeyframeHook = std::function<core::Status(core::Timestamp previous, core::Timestamp current,
                                                  const core::Element& element)>;
  void setKeyframeHook(KeyframeHook hook) { hook_ = std::move(hook); }
  /// Whether process() creates poses itself (the pose-source role) or leaves it to the hook.
  void setCreatesPoses(bool on) { creates_poses_ = on; }

  const LidarOdometryOptions& options() const { return options_; }
  LidarOdometryStats stats() const;
  /// T_odom_base at `t` interpolated between scans; nullopt outside them.
  std::optional<core::Pose3> poseAt(core::Timestamp t) const;
  /// The noise of the motion between t0 and t1 (BetweenPose3 error layout).
  core::Result<core::RelativeMotion> motionBetween(core::Timestamp t0, core::Timestamp t1) const;

 private:
  LidarOdometryPlugin(std::string name, const LidarOdometryOptions& options);
  struct Sample {
    core::Timestamp t;
    core::Pose3 T_odom_base;
    double distance = 0.0;  ///< path length from the first scan, m
    double rotation = 0.0;  ///< accumulated rotation angle, rad
  };
  Sample sampleAtLocked(core::Timestamp t) const;
  /// The motion and its noise between two samples (no lock needed: pure).
  core::RelativeMotion motionOf(const Sample& s0, const Sample& s1) const;
  core::Status attachKeyframe(core::Timestamp t, const registration::Points& cloud,
                              const std::string& sensor);

  std::string name_;
  LidarOdometryOptions options_;
  core::MapperContext* mapper_ = nullptr;
  LidarOdometryPipeline pipeline_;
  mutable std::mutex mutex_;
  std::vector<Sample> samples_;
  bool complete_ = false;
  std::optional<core::Timestamp> last_keyframe_;
  core::Pose3 last_keyframe_pose_;
  LidarOdometryStats stats_;
  KeyframeHook hook_;
  bool creates_poses_ = true;
};

/// The between role: wraps a LidarOdometryPlugin and turns consecutive
/// keyframes into BetweenPose3 factors.
class LidarOdometryBetweenPlugin : public core::MeasurementPlugin {
 public:
  static core::Result<std::unique_ptr<LidarOdometryBetweenPlugin>> create(
      std::string name, const LidarOdometryOptions& options);

  std::string name() const override { return odometry_->name(); }
  std::vector<std::string> sensors() const override { return odometry_->sensors(); }
  core::Status start(core::MapperContext& mapper) override;
  core::Status process(const core::Element& element) override;
  void stop() override { odometry_->stop(); }
  const LidarOdometryPlugin& odometry() const { return *odometry_; }

 private:
  explicit LidarOdometryBetweenPlugin(std::unique_ptr<LidarOdometryPlugin> odometry)
      : odometry_(std::move(odometry)) {}
  std::unique_ptr<LidarOdometryPlugin> odometry_;
  core::MapperContext* mapper_ = nullptr;
  std::optional<core::ElementId> previous_element_;
};

/// Registers "lidar_odometry" (pose source) and "lidar_odometry_between" (measurement).
core::Status registerLidarOdometryPlugins(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
