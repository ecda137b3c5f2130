// icp_3d: 3D lidar loop closure (measurement plugin). Keyframe clouds are
// kept, prepared for GICP once; each new keyframe looks for places seen
// before and verifies every candidate geometrically before it becomes a
// robust BetweenPose3 loop factor (FactorMetadata::loop_closure).
//
//   keyframes   every keyframe_distance / keyframe_angle_deg of motion,
//               judged on the mapper's current estimates (the pose source,
//               e.g. lidar_odometry, made the pose at the same stamp);
//   candidates  (a) by pose: keyframes older than min_time_gap whose current
//               estimate is within loop_radius, nearest first; (b) by place:
//               Scan Context (Kim & Kim, IROS 2018) distance below
//               scan_context_threshold, whatever the estimated distance --
//               this finds loops after large drift, and gives the yaw guess;
//   verification GICP (registration::align) of the current cloud onto the
//               candidate's, from the estimate (a) or the Scan Context yaw (b);
//               accepted when converged, fitness >= min_fitness, rmse <=
//               max_rmse and no degenerate direction;
//   factor      T_base_old_base_new with the GICP covariance (floored by
//               min_sigma_*), Cauchy kernel `robust`.
//
// Precision matters more than recall: one false loop bends a whole map, so
// every threshold errs on the side of rejecting.
//
// Counters (stats()): keyframes, candidates tried, loops accepted/rejected.
// Threads: everything on the run loop (process); the GICP of one candidate
// costs a few tens of ms at the default voxel.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/scan_context.h"
#include "omnimapper/registration/registration.h"

namespace omnimapper::plugins {

struct Icp3dOptions {
  std::vector<std::string> sensors;  ///< one point-cloud sensor
  double keyframe_distance = 2.0;    ///< m
  double keyframe_angle = 0.35;      ///< rad (20 deg)
  double voxel = 0.4;                ///< m, downsampling of the kept clouds
  double max_range = 60.0;           ///< m, crop of the kept clouds
  double loop_radius = 10.0;         ///< m, candidates by estimated distance
  double min_time_gap = 20.0;        ///< s, a loop spans at least this
  int max_candidates = 2;            ///< pose candidates tried per keyframe
  bool scan_context = true;
  double scan_context_threshold = 0.2;       ///< 0..1
  double max_correspondence_distance = 1.0;  ///< m, GICP gate and inlier threshold
  double min_fitness = 0.6;                  ///< inlier fraction of the verified match
  double max_rmse = 0.5;                     ///< m (point-to-point: grows with the point spacing)
  double min_sigma_translation = 0.05;       ///< m
  double min_sigma_rotation = 0.01;          ///< rad
  core::RobustKernel robust = *core::RobustKernel::create(core::RobustKernel::Type::kCauchy, 1.0);

  core::Status validate() const;
  static const core::ParamSchema<Icp3dOptions>& schema();
};

struct Icp3dStats {
  std::size_t keyframes = 0;
  std::size_t candidates = 0;
  std::size_t loops = 0;
  std::size_t rejected = 0;
  std::size_t scan_context_loops = 0;  ///< of `loops`, found by Scan Context
  /// CPU time of the run-loop thread (s): keyframe clouds (crop, voxel grid, GICP covariances,
  /// Scan Context), the candidate search, and GICP verification. stop()
  /// logs them at info level.
  double prepare_s = 0.0;
  double search_s = 0.0;
  double verify_s = 0.0;
};

class Icp3dPlugin : public core::MeasurementPluginBase<Icp3dOptions> {
 public:
  static core::Result<std::unique_ptr<Icp3dPlugin>> create(std::string name,
                                                           const Icp3dOptions& options);
  static core::Result<Icp3dOptions> optionsFrom(const core::ParameterMap& params);

  core::Status start(core::MapperContext& mapper) override;
  core::Status process(const core::Element& element) override;
  void stop() override;
  const Icp3dStats& stats() const { return stats_; }

 private:
  Icp3dPlugin(std::string name, const Icp3dOptions& options)
      : MeasurementPluginBase(std::move(name), options) {}
  struct Keyframe {
    core::Key key;
    core::Timestamp stamp;
    core::ElementId element = 0;
    std::shared_ptr<const registration::PreparedCloud> cloud;
    ScanContext context;
  };
  struct Candidate {
    std::size_t index;
    Eigen::Isometry3d guess;  ///< T_old_new, lidar frames
    bool by_context = false;
  };
  core::Result<core::Pose3> basePose(core::Key key) const;
  std::vector<Candidate> candidatesFor(const Keyframe& current, const core::Pose3& pose,
                                       const core::Pose3& T_base_lidar) const;
  core::Status verify(const Keyframe& current, const Candidate& c, const core::Pose3& T_base_lidar);

  std::vector<Keyframe> keyframes_;
  std::optional<core::Pose3> last_keyframe_pose_;
  Icp3dStats stats_;
};

core::Status registerIcp3dPlugin(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
