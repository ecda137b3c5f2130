// LidarOdometryPipeline: scan-to-map lidar odometry after KISS-ICP (Vizzo,
// Guadagnino, Mersch, Wiesmann, Behley, Stachniss, "KISS-ICP: In Defense of
// Point-to-Point ICP", RA-L 2023). One call per scan:
//
//   1. optional KITTI vertical-angle correction and deskewing (constant velocity),
//   2. range crop [min_range, max_range],
//   3. two voxel grids: 0.5 x voxel_size for the map, 1.5 x voxel_size for registration,
//   4. robust point-to-point ICP of the coarse frame against a voxel-hash local
//      map, from the constant-velocity prediction, with the correspondence
//      threshold 3 sigma and a Geman-McClure kernel of width sigma / 3,
//   5. the adaptive threshold sigma from the deviations between prediction and
//      ICP result (only motions above min_motion count),
//   6. the fine frame, moved to the new pose, added to the map; voxels beyond
//      max_range from the sensor dropped.
//
// Frames: points are in the lidar frame; poses are T_odom_lidar, with the
// odometry frame = the lidar frame of the first scan. Stamps are dataset time.
//
// Threads: not thread-safe; one owner (the plugin, under its mutex).
// Errors: a scan with too few finite points in range is an error naming the
// count; the pipeline keeps its state and the caller decides (the plugin then
// extrapolates the constant-velocity model and counts the failure).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/registration/cloud.h"
#include "omnimapper/registration/registration.h"
#include "omnimapper/registration/voxel_hash_map.h"

namespace omnimapper::plugins {

struct LidarOdometryPipelineOptions {
  double max_range = 100.0;  ///< m, > 0: farther returns are dropped
  double min_range = 0.0;    ///< m, >= 0, < max_range: nearer returns (the vehicle) are dropped
  /// Map voxel edge, m; 0 = max_range / 100 (KISS-ICP's choice).
  double voxel_size = 0.0;
  int max_points_per_voxel = 20;  ///< map points kept per voxel
  /// sigma before the first motion sample, m (KISS-ICP: 2 m).
  double initial_threshold = 2.0;
  /// Model deviations below this (m, translation + arc at max_range) do not
  /// update sigma: a standing vehicle would otherwise shrink it to zero.
  double min_motion = 0.1;
  /// ICP residual: point_to_plane (the default) or point_to_point (KISS-ICP's
  /// own). point_to_plane uses the normal of the matched map voxel where its
  /// points are planar (VoxelHashMapOptions::normals), point-to-point
  /// elsewhere. On flat ground a spinning lidar's rings land on ground that
  /// the map has only seen behind the moving sensor; their point-to-point
  /// residuals pull the scan back (odometry too short), point-to-plane ones
  /// only fix height, roll and pitch (docs/plugins/lidar_odometry.md).
  registration::Method icp_method = registration::Method::kPointToPlane;
  /// point_to_plane: a voxel is planar when its smallest / middle covariance
  /// eigenvalue is below this (0, 1).
  double planarity_ratio = 0.1;
  int max_iterations = 100;   ///< ICP iterations per scan
  double convergence = 1e-4;  ///< ICP stop: update below this (m and rad)
  /// Rotate every point about the horizontal axis perpendicular to its
  /// direction by this angle (deg): KITTI's known vertical calibration error
  /// (0.205 deg in public lidar-odometry code). 0 disables.
  double vertical_angle_correction_deg = 0.0;
  /// Undo the motion during the sweep with the constant-velocity model.
  /// Point times come from the azimuth (a spinning lidar turning
  /// counter-clockwise, the sweep ending at the scan stamp). KITTI's odometry
  /// scans are already compensated: leave it off there.
  bool deskew = false;
  /// Scans with fewer registration points than this fail.
  std::size_t min_points = 100;

  core::Status validate() const;
  double voxel() const { return voxel_size > 0.0 ? voxel_size : max_range / 100.0; }
};

/// CPU time of one scan's stages (s, the calling thread's CLOCK_THREAD_CPUTIME_ID).
struct LidarOdometryStageTimes {
  double preprocess = 0.0;    ///< range crop, vertical-angle correction, deskew
  double downsample = 0.0;    ///< the two voxel grids
  double registration = 0.0;  ///< ICP against the local map
  double map_update = 0.0;    ///< moving the frame and adding it to the map

  LidarOdometryStageTimes& operator+=(const LidarOdometryStageTimes& o) {
    preprocess += o.preprocess;
    downsample += o.downsample;
    registration += o.registration;
    map_update += o.map_update;
    return *this;
  }
};

/// What one scan produced.
struct LidarOdometryStep {
  Eigen::Isometry3d T_odom_lidar = Eigen::Isometry3d::Identity();
  /// ICP's covariance of the scan-to-map pose (right perturbation, (v, w)).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  double threshold = 0.0;  ///< sigma used for this scan (m)
  double fitness = 0.0;    ///< ICP inlier fraction
  int iterations = 0;
  bool first = false;  ///< the first scan (no registration)
  std::size_t map_points = 0;
  LidarOdometryStageTimes times;
  /// The scan voxelised at 0.5 x voxel_size, lidar frame (what the map
  /// received; the plugin keeps it for map outputs).
  registration::Points frame;
};

class LidarOdometryPipeline {
 public:
  explicit LidarOdometryPipeline(const LidarOdometryPipelineOptions& options);

  /// Registers one scan taken at `stamp` (strictly after the previous one).
  core::Result<LidarOdometryStep> registerScan(const registration::Points& scan,
                                               core::Timestamp stamp);

  const LidarOdometryPipelineOptions& options() const { return options_; }
  const registration::VoxelHashMap& localMap() const { return map_; }
  /// Poses of every registered scan so far, T_odom_lidar.
  const std::vector<Eigen::Isometry3d>& poses() const { return poses_; }

 private:
  registration::Points preprocess(const registration::Points& scan,
                                  const Eigen::Isometry3d& delta) const;
  Eigen::Isometry3d prediction() const;
  double threshold() const;
  void updateThreshold(const Eigen::Isometry3d& deviation);

  LidarOdometryPipelineOptions options_;
  registration::VoxelHashMap map_;
  std::vector<Eigen::Isometry3d> poses_;
  std::vector<core::Timestamp> stamps_;
  double model_sse_ = 0.0;
  std::size_t model_samples_ = 0;
};

/// KITTI's vertical-angle correction of one point (see the option).
Eigen::Vector3d correctVerticalAngle(const Eigen::Vector3d& p, double angle_rad);

}  // namespace omnimapper::plugins
