// PlaneLandmarksPlugin ("plane_landmarks"): planar surface SLAM (Trevor,
// Rogers, Christensen, "Planar surface SLAM with 3D and 2D sensors", ICRA
// 2012). See docs/plugins/plane_landmarks.md and docs/plane_frames.md.
//
// For each element (core::RgbdFrame, or core::PointCloud in the sensor
// frame) it
//   1. extracts planes: an RGB-D frame is back-projected to an organised
//      cloud (every `stride`-th pixel); organised clouds are segmented by
//      PCL's OrganizedMultiPlaneSegmentation on IntegralImageNormalEstimation
//      normals (Trevor et al., "Efficient organized point cloud segmentation
//      with connected components", 2013), unorganised ones by repeated RANSAC
//      (pcl::SACSegmentation, inliers removed after each plane); each
//      segment's inliers are refitted by total least squares (fitPlane);
//   2. moves each fit into the world with T_world_base (the pose's current
//      estimate) * T_base_sensor, and associates it with a landmark by
//      normal angle, centroid distance and boundary overlap (associatePlane),
//      else declares a new Plane3 landmark p<i> (MapperContext::addVariable);
//   3. adds a core::PosePlaneFactor per observation, in the base frame, with
//      the fit's covariance (planeCovariance) and the configured robust kernel;
//   4. attaches the frame's observations (PlaneObservations, base frame) to
//      the pose, so the `landmarks` output writes the boundaries at the
//      optimised poses (OUT/landmarks.json).
//
// Poses: getSymbolAtTime(stamp) for every frame with a plane, or with
// `keyframes_only` only the stamps at which another plugin -- listed before
// this one in the config, e.g. rgbd_odometry -- already made a pose
// (findSymbolAtTime); other frames are skipped, so every pose keeps its
// odometry link. Needs a 3D map.
//
// Thread-safety: run-loop thread only (process); no worker.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/plane_fit.h"

namespace omnimapper::plugins {

/// How planes are found in one cloud (extractPlanes).
struct PlaneExtractionOptions {
  int stride = 2;          ///< pixel step when an RGB-D frame is back-projected
  double min_depth = 0.3;  ///< m, nearer depth pixels are ignored
  double max_depth = 6.0;  ///< m, farther ones too
  int min_inliers = 1000;  ///< points of the smallest plane reported
  int max_planes = 10;     ///< largest planes kept per cloud
  /// Segments whose refitted inliers lie farther than this from their plane
  /// (RMS) are curved surfaces (a sofa, a cylinder), not planes, and dropped.
  double max_rms = 0.01;  ///< m
  /// The refit drops inliers farther than this many robust sigmas (1.4826 x
  /// the median absolute deviation of the residuals; the cut at least 1 mm)
  /// from the residuals' median and refits, until none is dropped (at most 5
  /// rounds); a step a region leaked across (a picture on a wall) then no
  /// longer pulls the plane. 0: a plain least-squares refit.
  double trim_sigmas = 3.0;
  /// OrganizedMultiPlaneSegmentation: neighbouring normals within this angle
  /// and points within `distance_threshold` of the region's plane join it.
  double angular_threshold = 3.0 * M_PI / 180.0;  ///< rad
  double distance_threshold = 0.02;               ///< m
  double max_curvature = 0.01;     ///< points with larger surface curvature start no region
  double normal_smoothing = 10.0;  ///< integral-image window, pixels
  double max_depth_change = 0.02;  ///< relative depth jump that breaks a normal's window
  /// RANSAC for unorganised clouds: inlier distance and iterations per plane.
  double ransac_distance = 0.02;  ///< m
  int ransac_iterations = 500;
};

/// Planes of one cloud in its own frame, largest first, each a fitPlane of
/// its segment (oriented towards the cloud's origin) with an RMS residual of
/// at most max_rms. An organised cloud
/// (height > 1, NaN where invalid) goes through OrganizedMultiPlaneSegmentation,
/// an unorganised one through repeated RANSAC. Empty for a cloud without a
/// plane of min_inliers points; error only for a malformed cloud (point count
/// != width * height).
core::Result<std::vector<PlaneFit>> extractPlanes(const core::PointCloud& cloud,
                                                  const PlaneExtractionOptions& o);

/// An organised cloud from a depth image (kDepth32f, m): every stride-th
/// pixel in both directions, camera frame (x right, y down, z forward), NaN
/// outside [min_depth, max_depth] or without depth. Error for a non-depth
/// image or intrinsics without focal lengths.
core::Result<core::PointCloud> backProjectDepth(const core::Image& depth,
                                                const core::CameraIntrinsics& k, int stride,
                                                double min_depth, double max_depth);

/// What one frame saw, attached to its pose (MapperContext::attachSensorData):
/// each observed plane in the base frame with the landmark it was associated
/// with. Read by the `landmarks` output plugin.
struct PlaneObservations : core::RawData {
  struct Observation {
    core::Key landmark;
    PlaneFit plane_base;  ///< plane, centroid, hull in the base frame
  };
  std::vector<Observation> observations;
  std::size_t byteSize() const override;
};

struct PlaneLandmarksOptions {
  std::vector<std::string> sensors;  ///< RGB-D or point-cloud sensor ids (at least one)
  PlaneExtractionOptions extraction;
  PlaneAssociationOptions association;
  PlaneNoiseOptions noise;
  /// On each pose-plane factor (whitened residual): Huber at 2 sigma.
  core::RobustKernel robust = *core::RobustKernel::create(core::RobustKernel::Type::kHuber, 2.0);
  std::string symbol = "p";     ///< key symbol of the plane landmarks (one letter, not 'x')
  bool keyframes_only = false;  ///< observe only at poses another plugin made

  /// The ranges of PlaneLandmarksPlugin::schema() and the two-key rules.
  core::Status validate() const;
};

class PlaneLandmarksPlugin : public core::MeasurementPluginBase<PlaneLandmarksOptions> {
 public:
  static core::Result<std::unique_ptr<PlaneLandmarksPlugin>> create(
      std::string name, const PlaneLandmarksOptions& options);
  static core::Result<PlaneLandmarksOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/plane_landmarks.md holds schema().table()).
  static const core::ParamSchema<PlaneLandmarksOptions>& schema();

  /// Error in a 2D map.
  core::Status start(core::MapperContext& context) override;
  /// One RgbdFrame or PointCloud; error for another payload (naming the element).
  core::Status process(const core::Element& element) override;

  /// The landmarks so far (world frame, the estimates when last associated).
  const std::vector<PlaneLandmark>& landmarks() const { return landmarks_; }
  std::size_t observations() const { return observations_; }
  std::size_t framesUsed() const { return frames_used_; }

 private:
  PlaneLandmarksPlugin(std::string name, const PlaneLandmarksOptions& options)
      : MeasurementPluginBase(std::move(name), options) {}
  /// The planes of one payload in its sensor frame.
  core::Result<std::vector<PlaneFit>> planesOf(const core::Element& element) const;

  std::vector<PlaneLandmark> landmarks_;
  std::size_t observations_ = 0;
  std::size_t frames_used_ = 0;
};

/// Registers "plane_landmarks" (measurement), "plane_relations" (measurement,
/// plane_relations.h) and "landmarks" (output, landmarks_output.h).
core::Status registerPlaneLandmarksPlugins(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
