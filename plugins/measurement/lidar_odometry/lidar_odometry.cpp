#include "omnimapper/plugins/lidar_odometry.h"

#include <algorithm>
#include <cmath>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/math/so3.h"
#include "omnimapper/plugins/vocabulary.h"
#include "omnimapper/registration/voxel_grid.h"
#include "plugin_params.h"
#include "stage_clock.h"

namespace omnimapper::plugins {

using core::Pose3;
using core::RelativeMotion;

// ---- options ------------------------------------------------------------------

const core::ParamSchema<LidarOdometryOptions>& LidarOdometryOptions::schema() {
  using O = LidarOdometryOptions;
  using R = core::ParamRange;
  return detail::schemaOnce<O>("lidar_odometry", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors, "point-cloud sensor id (reserved: set from `sensors`)");
    s.real(
        "max_range", [](O& o) -> double& { return o.pipeline.max_range; }, R::openLow(0.0, 1000.0),
        "m", "farther returns are dropped; the local map's radius");
    s.real(
        "min_range", [](O& o) -> double& { return o.pipeline.min_range; }, R::closed(0.0, 1000.0),
        "m", "nearer returns (the vehicle itself) are dropped; < `max_range`");
    s.real(
        "voxel_size", [](O& o) -> double& { return o.pipeline.voxel_size; }, R::closed(0.0, 100.0),
        "m", "local-map voxel; 0: max_range / 100");
    s.integer(
        "max_points_per_voxel", [](O& o) -> int& { return o.pipeline.max_points_per_voxel; }, 1,
        1000, "local-map points kept per voxel");
    s.real(
        "initial_threshold", [](O& o) -> double& { return o.pipeline.initial_threshold; },
        R::openLow(0.0, 100.0), "m", "correspondence sigma before the first motion sample");
    s.real(
        "min_motion", [](O& o) -> double& { return o.pipeline.min_motion; }, R::closed(0.0, 100.0),
        "m", "model deviations below this do not adapt the threshold");
    s.choice(
        "icp_method", [](O& o) -> registration::Method& { return o.pipeline.icp_method; },
        std::vector<std::pair<std::string, registration::Method>>{
            {"point_to_point", registration::Method::kPointToPoint},
            {"point_to_plane", registration::Method::kPointToPlane}},
        "ICP residual; point_to_plane uses the normals of planar map voxels (point-to-point "
        "elsewhere): no pull back on flat ground");
    s.real(
        "planarity_ratio", [](O& o) -> double& { return o.pipeline.planarity_ratio; },
        R::open(0.0, 1.0), "", "point_to_plane: a map voxel is planar below this eigenvalue ratio");
    s.integer(
        "max_iterations", [](O& o) -> int& { return o.pipeline.max_iterations; }, 1, 10000,
        "ICP iterations per scan");
    s.real(
        "convergence", [](O& o) -> double& { return o.pipeline.convergence; }, R::openLow(0.0, 1.0),
        "m, rad", "ICP stops when an update is below this");
    s.real(
        "vertical_angle_correction_deg",
        [](O& o) -> double& { return o.pipeline.vertical_angle_correction_deg; },
        R::closed(-5.0, 5.0), "deg", "KITTI's vertical calibration error (0.205); 0: off");
    s.flag(
        "deskew", [](O& o) -> bool& { return o.pipeline.deskew; },
        "undo the sweep's motion (constant velocity, time from azimuth)");
    s.real("keyframe_distance", &O::keyframe_distance, R::closed(0.0, 1000.0), "m",
           "a new pose after this much travel; 0 and keyframe_angle_deg 0: every scan");
    s.angleDeg("keyframe_angle_deg", &O::keyframe_angle, R::closed(0.0, 180.0),
               "a new pose after this much rotation");
    s.real("translation_sigma_per_metre", &O::translation_sigma_per_metre, R::closed(0.0, 10.0),
           "m/sqrt(m)", "translation noise of a relative motion");
    s.real("rotation_sigma_per_metre", &O::rotation_sigma_per_metre, R::closed(0.0, 10.0),
           "rad/sqrt(m)", "rotation noise per distance travelled");
    s.real("rotation_sigma_per_radian", &O::rotation_sigma_per_radian, R::closed(0.0, 10.0),
           "rad/sqrt(rad)", "rotation noise per angle turned");
    s.real("min_sigma_translation", &O::min_sigma_translation, R::openLow(0.0, 10.0), "m",
           "floor of the translation sigma");
    s.real("min_sigma_rotation", &O::min_sigma_rotation, R::openLow(0.0, 10.0), "rad",
           "floor of the rotation sigma");
    s.flag("attach_clouds", &O::attach_clouds, "keep keyframe clouds for map outputs");
    s.real("map_voxel", &O::map_voxel, R::openLow(0.0, 100.0), "m",
           "voxel of the kept keyframe clouds");
  });
}

Status LidarOdometryOptions::validate() const {
  if (Status s = schema().check(*this); !s) return s;
  if (sensors.size() != 1) {
    return Status::Error("lidar_odometry: needs exactly one sensor (has " +
                         std::to_string(sensors.size()) + ")");
  }
  return pipeline.validate();
}

// ---- the pose source -----------------------------------------------------------

LidarOdometryPlugin::LidarOdometryPlugin(std::string name, const LidarOdometryOptions& options)
    : name_(std::move(name)), options_(options), pipeline_(options.pipeline) {}

Result<std::unique_ptr<LidarOdometryPlugin>> LidarOdometryPlugin::create(
    std::string name, const LidarOdometryOptions& options) {
  if (Status s = options.validate(); !s) return Status::Error(name + ": " + s.message());
  return std::unique_ptr<LidarOdometryPlugin>(new LidarOdometryPlugin(std::move(name), options));
}

Result<LidarOdometryOptions> LidarOdometryPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(
      LidarOdometryOptions::schema(), p,
      [](const LidarOdometryOptions& o, const core::ParameterMap& p) {
        if (o.pipeline.min_range < o.pipeline.max_range) return Status::Ok();
        return Status::Error(p.describeKey("min_range") + ": must be below max_range");
      });
}

Status LidarOdometryPlugin::start(core::MapperContext& mapper) {
  if (mapper.options().dimension != 3) {
    return Status::Error("lidar_odometry '" + name_ + "': needs a 3D map (mapper.dimension: 3)");
  }
  mapper_ = &mapper;
  return Status::Ok();
}

void LidarOdometryPlugin::stop() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!complete_ && stats_.scans > 0) {
    // The per-stage cost for the run's log (docs/benchmarks.md quotes it).
    const std::size_t n = stats_.scans - stats_.failures;
    const double per = n > 0 ? 1e3 / static_cast<double>(n) : 0.0;
    const LidarOdometryStageTimes& t = stats_.stages;
    detail::logger("plugin." + name_)
        ->info(
            "{}: {} scans ({} failed), {} keyframes; ms per scan: preprocess (crop, deskew) "
            "{:.2f}, downsample {:.2f}, register {:.2f}, map update {:.2f}, keyframe cloud "
            "{:.2f}; total {:.2f}",
            name_, stats_.scans, stats_.failures, stats_.keyframes, t.preprocess * per,
            t.downsample * per, t.registration * per, t.map_update * per, stats_.attach_s * per,
            (stats_.registration_s + stats_.attach_s) * per);
  }
  complete_ = true;
}

LidarOdometryStats LidarOdometryPlugin::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

Status LidarOdometryPlugin::process(const core::Element& e) {
  if (mapper_ == nullptr) return Status::Error("lidar_odometry: process() before start()");
  const auto cloud = e.rawAs<core::PointCloud>();
  if (!cloud) {
    return Status::Error("lidar_odometry '" + name_ + "': element " + detail::locationOf(e) +
                         " of sensor '" + e.sensor + "' is not a point cloud");
  }
  Pose3 T_base_lidar;
  if (mapper_->sensorFrames().contains(e.sensor)) {
    auto T = mapper_->sensorFrames().T_base_sensor3(e.sensor, e.stamp);
    if (!T.ok()) return Status::Error("lidar_odometry '" + name_ + "': " + T.error());
    T_base_lidar = *T;
  }
  const registration::Points scan = registration::toPoints(*cloud);  // finite points only

  detail::StageClock clock;
  auto step = pipeline_.registerScan(scan, e.stamp);
  const double elapsed = clock.lap();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.scans;
    stats_.registration_s += elapsed;
    if (!step.ok()) {
      ++stats_.failures;
      detail::logger("plugin." + name_)
          ->warn("{}: scan {} skipped: {}", name_, detail::locationOf(e), step.error());
      return Status::Ok();
    }
    stats_.stages += step->times;
  }

  // The odometry frame is the base frame at the first scan:
  // T_odom_base = T_base_lidar * T_odom_lidar * T_base_lidar^-1.
  const Pose3 T_odom_base =
      T_base_lidar * Pose3::fromMatrix(step->T_odom_lidar.matrix()) * T_base_lidar.inverse();
  bool keyframe = false;
  std::optional<Timestamp> previous;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Sample s{e.stamp, T_odom_base, 0.0, 0.0};
    if (!samples_.empty()) {
      const Pose3 d = samples_.back().T_odom_base.between(T_odom_base);
      s.distance = samples_.back().distance + d.translation().norm();
      s.rotation = samples_.back().rotation + core::rotationAngle(d.rotation());
    }
    samples_.push_back(s);
    if (!last_keyframe_) {
      keyframe = true;
    } else {
      const Pose3 since = last_keyframe_pose_.between(T_odom_base);
      const bool every_scan = options_.keyframe_distance <= 0.0 && options_.keyframe_angle <= 0.0;
      keyframe = every_scan ||
                 (options_.keyframe_distance > 0.0 &&
                  since.translation().norm() >= options_.keyframe_distance) ||
                 (options_.keyframe_angle > 0.0 &&
                  core::rotationAngle(since.rotation()) >= options_.keyframe_angle);
    }
    if (keyframe) {
      previous = last_keyframe_;
      last_keyframe_ = e.stamp;
      last_keyframe_pose_ = T_odom_base;
      ++stats_.keyframes;
    }
  }
  if (!keyframe) return Status::Ok();
  // Outside mutex_: the mapper calls relativePose() from getSymbolAtTime.
  if (creates_poses_) mapper_->getSymbolAtTime(e.stamp);
  if (hook_) {
    if (Status s = hook_(previous.value_or(e.stamp), e.stamp, e); !s) return s;
  }
  if (!options_.attach_clouds) return Status::Ok();
  detail::StageClock attach_clock;
  const Status attached = attachKeyframe(e.stamp, step->frame, e.sensor);
  const double attach_s = attach_clock.lap();
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.attach_s += attach_s;
  return attached;
}

Status LidarOdometryPlugin::attachKeyframe(Timestamp t, const registration::Points& frame,
                                           const std::string& sensor) {
  // The fine frame is already voxelised at half the map voxel; a coarser
  // map_voxel thins it further so long runs keep little memory per keyframe.
  const registration::Points kept = registration::voxelDownsample(frame, options_.map_voxel);
  auto cloud = std::make_shared<core::PointCloud>();
  cloud->points.reserve(kept.size());
  for (const Eigen::Vector3d& p : kept) cloud->points.push_back(p.cast<float>());
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  return mapper_->attachSensorData(mapper_->getSymbolAtTime(t), sensor, std::move(cloud));
}

LidarOdometryPlugin::Sample LidarOdometryPlugin::sampleAtLocked(Timestamp t) const {
  auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                             [](const Sample& s, Timestamp x) { return s.t < x; });
  if (it == samples_.end()) return samples_.back();
  if (it->t == t || it == samples_.begin()) return *it;
  const Sample& a = *(it - 1);
  const Sample& b = *it;
  const double alpha = core::secondsBetween(a.t, t) / core::secondsBetween(a.t, b.t);
  return Sample{t, core::interpolate(a.T_odom_base, b.T_odom_base, alpha),
                a.distance + alpha * (b.distance - a.distance),
                a.rotation + alpha * (b.rotation - a.rotation)};
}

std::optional<Pose3> LidarOdometryPlugin::poseAt(Timestamp t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty() || t < samples_.front().t || t > samples_.back().t) return std::nullopt;
  return sampleAtLocked(t).T_odom_base;
}

RelativeMotion LidarOdometryPlugin::motionOf(const Sample& s0, const Sample& s1) const {
  const LidarOdometryOptions& o = options_;
  const double d = s1.distance - s0.distance;
  const double a = s1.rotation - s0.rotation;
  const double var_t = std::max(o.min_sigma_translation * o.min_sigma_translation,
                                o.translation_sigma_per_metre * o.translation_sigma_per_metre * d);
  const double var_r = std::max(o.min_sigma_rotation * o.min_sigma_rotation,
                                o.rotation_sigma_per_metre * o.rotation_sigma_per_metre * d +
                                    o.rotation_sigma_per_radian * o.rotation_sigma_per_radian * a);
  // BetweenPose3's rotation error is the quaternion vector part, half the
  // rotation vector: its variance is a quarter of var_r.
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  cov.diagonal() << var_t, var_t, var_t, var_r / 4.0, var_r / 4.0, var_r / 4.0;
  return RelativeMotion::available(s0.T_odom_base.between(s1.T_odom_base), cov);
}

Result<RelativeMotion> LidarOdometryPlugin::motionBetween(Timestamp t0, Timestamp t1) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty() || t0 < samples_.front().t || t1 > samples_.back().t || !(t0 < t1)) {
    return Status::Error("lidar_odometry '" + name_ + "': no scans cover [" + t0.toString() + ", " +
                         t1.toString() + "]");
  }
  return motionOf(sampleAtLocked(t0), sampleAtLocked(t1));
}

RelativeMotion LidarOdometryPlugin::relativePose(Timestamp t0, Timestamp t1) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty())
    return complete_ ? RelativeMotion::never() : RelativeMotion::notYetAvailable();
  if (!(t0 < t1) || t0 < samples_.front().t) return RelativeMotion::never();
  if (t1 > samples_.back().t) {
    return complete_ ? RelativeMotion::never() : RelativeMotion::notYetAvailable();
  }
  return motionOf(sampleAtLocked(t0), sampleAtLocked(t1));
}

// ---- the between role ------------------------------------------------------------

Result<std::unique_ptr<LidarOdometryBetweenPlugin>> LidarOdometryBetweenPlugin::create(
    std::string name, const LidarOdometryOptions& options) {
  auto odometry = LidarOdometryPlugin::create(std::move(name), options);
  if (!odometry.ok()) return odometry.status();
  return std::unique_ptr<LidarOdometryBetweenPlugin>(
      new LidarOdometryBetweenPlugin(std::move(odometry).value()));
}

Status LidarOdometryBetweenPlugin::start(core::MapperContext& mapper) {
  if (Status s = odometry_->start(mapper); !s) return s;
  mapper_ = &mapper;
  odometry_->setCreatesPoses(false);
  odometry_->setKeyframeHook(
      [this](Timestamp previous, Timestamp current, const core::Element& e) -> Status {
        const core::Key key = mapper_->getSymbolAtTime(current);
        const std::optional<core::ElementId> before = previous_element_;
        previous_element_ = e.id;
        if (!(previous < current)) return Status::Ok();  // the first keyframe
        auto motion = odometry_->motionBetween(previous, current);
        if (!motion.ok()) return motion.status();
        auto noise = core::NoiseModel::fromCovariance(motion->covariance);
        if (!noise.ok()) return Status::Error(odometry_->name() + ": " + noise.error());
        core::FactorMetadata meta;
        meta.plugin = odometry_->name();
        meta.time = core::TimeRange::between(previous, current);
        if (before) meta.source_elements = {*before, e.id};
        return mapper_->addFactor(
            std::make_shared<core::BetweenPose3Factor>(mapper_->getSymbolAtTime(previous), key,
                                                       motion->T_b0_b1.pose3(), *noise),
            meta);
      });
  return Status::Ok();
}

Status LidarOdometryBetweenPlugin::process(const core::Element& element) {
  return odometry_->process(element);
}

Status registerLidarOdometryPlugins(core::PluginRegistry& registry) {
  const core::ParamTable table = LidarOdometryOptions::schema().table();
  if (Status s = registry.registerPosePlugin(
          "lidar_odometry", detail::factoryOf<core::PosePlugin, LidarOdometryPlugin>(), table);
      !s) {
    return s;
  }
  auto between =
      [](const std::string& name,
         const core::ParameterMap& params) -> Result<std::unique_ptr<core::MeasurementPlugin>> {
    auto options = LidarOdometryPlugin::optionsFrom(params);
    if (!options.ok()) return options.status();
    auto plugin = LidarOdometryBetweenPlugin::create(name, *options);
    if (!plugin.ok()) return plugin.status();
    return std::unique_ptr<core::MeasurementPlugin>(std::move(plugin).value());
  };
  return registry.registerMeasurementPlugin("lidar_odometry_between", between, table);
}

}  // namespace omnimapper::plugins
