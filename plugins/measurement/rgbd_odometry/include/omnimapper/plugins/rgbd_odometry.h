// RgbdOdometryPlugin ("rgbd_odometry"): frame-to-keyframe RGB-D odometry --
// projective point-to-plane ICP on the depth image (Newcombe et al.,
// "KinectFusion", ISMAR 2011, sec. 3.5; the point-to-plane metric of Chen &
// Medioni 1992) plus a photometric term on the grey image (Kerl, Sturm,
// Cremers, "Robust odometry estimation for RGB-D cameras", ICRA 2013), both in
// one Gauss-Newton problem, for each core::RgbdFrame (e.g. from the tum_rgbd
// reader). The photometric term is what constrains motion along a corridor
// whose end is out of depth range. See docs/plugins/rgbd_odometry.md.
//
// Each frame's depth is back-projected on a pixel grid (stride) into camera
// points; the keyframe also gets normals from its grid neighbours. A frame
// is aligned to the last keyframe by Gauss-Newton on SE(3): every source
// point is moved with the current estimate, projected into the keyframe's
// image to find its correspondence (no search), gated by distance and normal
// angle, and weighted by a Huber kernel; its grey value is compared with the
// keyframe's grey image at the projected pixel (bilinear, with the image
// gradient for the Jacobian), also Huber-weighted. The estimate starts from the
// previous frame's motion (constant velocity). When the motion since the
// keyframe exceeds keyframe_distance / keyframe_angle, or too few points
// still overlap, the frame becomes a keyframe: a pose from getSymbolAtTime
// and a BetweenPose3Factor from the previous keyframe whose covariance is
// sigma^2 (J^T J)^-1 (degenerate directions -- a single wall -- get a huge
// variance), plus the min_sigma floors in quadrature.
//
// Tracking loss: a frame that arrives more than max_frame_gap after the
// previous one (the constant-velocity guess and the projective association
// assume small motion), or whose alignment fails (too few valid points or
// correspondences), is not linked to the keyframe: it starts a new keyframe
// without an odometry factor (the Mapper's null-motion link is all that joins
// them) and is counted in trackingLost(). A loop closure can join it again.
//
// Loop closure (loop.enabled; rgbd_loop_closure.h): every keyframe's ORB
// features and a depth-only DepthKeyframe are kept; a new keyframe is matched
// against those older than loop_min_time_gap_s, verified by PnP RANSAC and the
// dense alignment, and added as a robust BetweenPose3Factor marked
// loop_closure. It is a stage of this plugin, not a plugin of its own, because
// the loop factors must join the odometry's keyframe poses: a separate plugin
// would make poses of its own, tied to the chain by weak null-motion links.
//
// Map data: with attach_keyframes (off by default) each keyframe's RgbdFrame is attached to its
// pose (MapperContext::attachSensorData), for tsdf_mesh and pointcloud_map.
// Memory: about 2 MB per 640x480 keyframe attached, plus ~1 MB of loop data.
//
// Frames: the camera frame (x right, y down, z forward), mapped to the base
// with the Mapper's SensorFrames (identity without an entry). Needs a 3D map.
// Thread-safety: run-loop thread only (process); no worker.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/rgbd_loop_closure.h"

namespace omnimapper::plugins {

struct RgbdOdometryOptions {
  std::vector<std::string> sensors;  ///< RGB-D sensor ids (at least one)
  int stride = 4;                    ///< pixel step of the source points and the keyframe grid
  double min_depth = 0.3;            ///< m
  double max_depth = 10.0;           ///< m (16-bit TUM depth ends at 13.1 m)
  int max_iterations = 30;
  double max_correspondence_distance = 0.1;       ///< m
  double max_normal_angle = 30.0 * M_PI / 180.0;  ///< rad, between the two surfaces' normals
  double huber = 0.01;  ///< m, point-to-plane residual of the Huber kernel
  /// Photometric term (grey levels 0..1, Kerl et al. "Robust odometry estimation for RGB-D
  /// cameras", ICRA 2013): residual sigma relative to the geometric one; 0 disables it.
  double photometric_sigma = 0.03;
  double geometric_sigma = 0.01;               ///< m, weighs the point-to-plane residuals
  double keyframe_distance = 0.1;              ///< m
  double keyframe_angle = 5.0 * M_PI / 180.0;  ///< rad
  double min_overlap = 0.4;                    ///< fraction of source points with a correspondence
  double residual_sigma_floor = 0.003;         ///< m
  /// Eigenvalues of J^T J below this fraction of the largest mark a
  /// degenerate direction (rotation measured in radians: at 1 m).
  double degeneracy_ratio = 1e-3;
  double min_sigma_translation = 0.002;            ///< m, added in quadrature
  double min_sigma_rotation = 0.1 * M_PI / 180.0;  ///< rad, added in quadrature
  /// s: a frame this long after the previous one is not tracked (tracking lost)
  double max_frame_gap = 1.0;
  /// Attach each keyframe's RgbdFrame to its pose (for tsdf_mesh, pointcloud_map);
  /// off by default: it keeps ~2 MB per 640x480 keyframe for the whole run.
  bool attach_keyframes = false;
  RgbdLoopOptions loop;  ///< the loop-closure stage (keys loop_*)

  /// The ranges of RgbdOdometryPlugin::schema(), a sensor, min_depth < max_depth.
  core::Status validate() const;
};

/// One frame-to-keyframe alignment (for tests and other programs).
struct DepthAlignment {
  bool ok = false;
  std::string failure;
  core::Pose3 T_ref_src;  ///< source camera in the reference camera frame
  /// Of the right perturbation (translation, rotation vector) of T_ref_src.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  double overlap = 0.0;  ///< source points with a correspondence / source points
  double rms = 0.0;      ///< point-to-plane, m
  int iterations = 0;
  bool degenerate = false;
};

/// A depth frame prepared for alignment: camera-frame vertices and normals
/// on the stride grid (KinectFusion's vertex and normal maps).
class DepthKeyframe {
 public:
  /// `color` (kRgb8, registered to depth, same size) adds the photometric
  /// term; an empty image (width 0) leaves the alignment geometric only.
  DepthKeyframe(const core::Image& depth, const core::Image& color, const core::CameraIntrinsics& k,
                const RgbdOdometryOptions& o);
  /// Aligns `source` (another frame) to this one from `guess` (T_this_source).
  DepthAlignment align(const DepthKeyframe& source, const core::Pose3& guess,
                       const RgbdOdometryOptions& o) const;
  std::size_t numValid() const;

 private:
  core::CameraIntrinsics k_;
  int stride_ = 1, gw_ = 0, gh_ = 0;
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<unsigned char> valid_;
  // Photometric data: grey image and its gradients at full resolution (as a
  // reference), grey value at each grid vertex (as a source).
  int width_ = 0, height_ = 0;
  std::vector<float> grey_, grad_u_, grad_v_;
  std::vector<float> vertex_grey_;
  std::vector<unsigned char> has_vertex_;
  bool sample(double u, double v, double* value, double* gu, double* gv) const;
  /// The Gauss-Newton normal equations of one alignment iterate.
  struct NormalEquations {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    double sse = 0.0;      ///< point-to-plane residuals squared, m^2
    std::size_t used = 0;  ///< geometric correspondences
  };
  /// Both terms at the iterate X = T_this_source.
  NormalEquations linearise(const DepthKeyframe& source, const core::Pose3& X,
                            const RgbdOdometryOptions& o) const;
  /// Point-to-plane residuals of the projectively associated vertices.
  void addGeometricTerms(const DepthKeyframe& source, const core::Pose3& X,
                         const RgbdOdometryOptions& o, NormalEquations* ne) const;
  /// Grey-value residuals (only with a colour image on both frames).
  void addPhotometricTerms(const DepthKeyframe& source, const core::Pose3& X,
                           const RgbdOdometryOptions& o, NormalEquations* ne) const;
};

class RgbdOdometryPlugin : public core::MeasurementPluginBase<RgbdOdometryOptions> {
 public:
  static core::Result<std::unique_ptr<RgbdOdometryPlugin>> create(
      std::string name, const RgbdOdometryOptions& options);
  static core::Result<RgbdOdometryOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/rgbd_odometry.md holds schema().table()).
  static const core::ParamSchema<RgbdOdometryOptions>& schema();

  core::Status start(core::MapperContext& context) override;
  /// One core::RgbdFrame. Error for another payload or a frame without depth.
  core::Status process(const core::Element& element) override;

  std::size_t keyframes() const { return keyframes_; }
  std::size_t failures() const { return failures_; }
  /// Frames that started a keyframe without an odometry factor (gap or failure).
  std::size_t trackingLost() const { return tracking_lost_; }
  std::size_t loopClosures() const { return loops_; }
  /// Logs the counters and the per-stage CPU times (info level).
  void stop() override;

 private:
  RgbdOdometryPlugin(std::string name, const RgbdOdometryOptions& options)
      : MeasurementPluginBase(std::move(name), options) {}

  std::shared_ptr<const DepthKeyframe> keyframe_;
  std::optional<core::Key> keyframe_key_;
  core::Timestamp keyframe_stamp_;
  core::ElementId keyframe_element_ = 0;
  core::Pose3 T_kf_last_;  ///< last frame in the keyframe's camera frame
  core::Pose3 last_step_;  ///< motion of the last frame (constant-velocity guess)
  std::size_t keyframes_ = 0, failures_ = 0, tracking_lost_ = 0;
  core::Timestamp last_stamp_;

  /// The loop-closure database: one entry per keyframe.
  struct Place {
    core::Key key;
    core::Timestamp stamp;
    core::ElementId element = 0;
    PlaceFeatures features;
    std::shared_ptr<const DepthKeyframe> depth;  ///< geometric only
  };
  std::vector<Place> places_;
  std::size_t loops_ = 0, loop_candidates_ = 0;
  double odometry_s_ = 0.0, loop_s_ = 0.0;  ///< thread CPU time per stage
  std::size_t frames_ = 0;

  /// An RGB-D frame with depth and intrinsics, else an error naming the element.
  core::Result<std::shared_ptr<const core::RgbdFrame>> checkedFrame(const core::Element& e) const;
  /// T_base_camera of the element's sensor (identity when it has no frame).
  core::Result<core::Pose3> baseFromCamera(const core::Element& e) const;
  /// Makes `keyframe` (element `e`, pose `key`) the one the next frames align to.
  void startKeyframe(std::shared_ptr<const DepthKeyframe> keyframe, core::Key key,
                     const core::Element& e);
  /// The odometry factor keyframe -> `key` from the camera-frame alignment `a`.
  core::Status addOdometryFactor(const DepthAlignment& a, const core::Pose3& T_bc,
                                 core::Key key, const core::Element& e);
  /// The new keyframe `key` (frame `frame`): stores it and looks for a loop.
  core::Status closeLoops(const core::Element& e, const core::RgbdFrame& frame, core::Key key,
                          const core::Pose3& T_bc);
  /// The noise model of a camera-frame relative pose with right-perturbation
  /// covariance `cov`, moved to the base frame and floored.
  core::Result<core::NoiseModel> betweenNoise(Eigen::Matrix<double, 6, 6> cov,
                                              const core::Pose3& T_bc, double min_sigma_t,
                                              double min_sigma_r) const;
};

/// Registers "rgbd_odometry" as a measurement plugin.
core::Status registerRgbdOdometryPlugin(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
