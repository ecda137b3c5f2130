#include "omnimapper/plugins/icp_3d.h"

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

const core::ParamSchema<Icp3dOptions>& Icp3dOptions::schema() {
  using O = Icp3dOptions;
  using R = core::ParamRange;
  return detail::schemaOnce<O>("icp_3d", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors, "point-cloud sensor id (reserved: set from `sensors`)");
    s.real("keyframe_distance", &O::keyframe_distance, R::openLow(0.0, 1000.0), "m",
           "a new keyframe after this much travel");
    s.angleDeg("keyframe_angle_deg", &O::keyframe_angle, R::openLow(0.0, 180.0),
               "or after this much rotation");
    s.real("voxel", &O::voxel, R::openLow(0.0, 10.0), "m", "downsampling of the kept clouds");
    s.real("max_range", &O::max_range, R::openLow(0.0, 1000.0), "m", "crop of the kept clouds");
    s.real("loop_radius", &O::loop_radius, R::openLow(0.0, 1000.0), "m",
           "candidates by estimated distance");
    s.real("min_time_gap", &O::min_time_gap, R::closed(0.0, 1e6), "s",
           "a loop spans at least this much time");
    s.integer("max_candidates", &O::max_candidates, 0, 100,
              "pose candidates verified per keyframe (nearest first)");
    s.flag("scan_context", &O::scan_context, "also search by Scan Context place descriptor");
    s.real("scan_context_threshold", &O::scan_context_threshold, R::openLow(0.0, 1.0), "",
           "Scan Context distance below which a place is a candidate");
    s.real("max_correspondence_distance", &O::max_correspondence_distance, R::openLow(0.0, 100.0),
           "m", "GICP correspondence gate and inlier threshold");
    s.real("min_fitness", &O::min_fitness, R::closed(0.0, 1.0), "",
           "inlier fraction a verified loop needs");
    s.real("max_rmse", &O::max_rmse, R::openLow(0.0, 100.0), "m",
           "inlier RMS distance a verified loop may have");
    s.real("min_sigma_translation", &O::min_sigma_translation, R::openLow(0.0, 100.0), "m",
           "floor of the loop factor's translation sigma");
    s.real("min_sigma_rotation", &O::min_sigma_rotation, R::openLow(0.0, 10.0), "rad",
           "floor of the loop factor's rotation sigma");
    s.custom("robust", detail::robustKernelParam(&O::robust), "robust kernel of the loop factors");
  });
}

Status Icp3dOptions::validate() const {
  if (Status s = schema().check(*this); !s) return s;
  if (sensors.size() != 1) {
    return Status::Error("icp_3d: needs exactly one sensor (has " + std::to_string(sensors.size()) +
                         ")");
  }
  return Status::Ok();
}

Result<std::unique_ptr<Icp3dPlugin>> Icp3dPlugin::create(std::string name,
                                                         const Icp3dOptions& options) {
  if (Status s = options.validate(); !s) return Status::Error(name + ": " + s.message());
  return std::unique_ptr<Icp3dPlugin>(new Icp3dPlugin(std::move(name), options));
}

Result<Icp3dOptions> Icp3dPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(Icp3dOptions::schema(), p);
}

Status Icp3dPlugin::start(core::MapperContext& mapper) { return startIn(3, "icp_3d", mapper); }

Result<Pose3> Icp3dPlugin::basePose(core::Key key) const {
  const auto v = context_->estimate(key);
  if (!v || v->type().kind != core::VariableKind::kPose3) {
    return Status::Error("icp_3d '" + name_ + "': no 3D estimate for " + key.toString());
  }
  return v->pose3();
}

Status Icp3dPlugin::process(const core::Element& e) {
  if (context_ == nullptr) return Status::Error("icp_3d: process() before start()");
  const auto cloud = e.rawAs<core::PointCloud>();
  if (!cloud) {
    return Status::Error("icp_3d '" + name_ + "': element " + detail::locationOf(e) +
                         " of sensor '" + e.sensor + "' is not a point cloud");
  }
  const core::Key key = context_->getSymbolAtTime(e.stamp);
  auto pose = basePose(key);
  if (!pose.ok()) return Status::Ok();  // no initial estimate yet: not a keyframe
  if (last_keyframe_pose_) {
    const Pose3 since = last_keyframe_pose_->between(*pose);
    if (since.translation().norm() < options_.keyframe_distance &&
        core::rotationAngle(since.rotation()) < options_.keyframe_angle) {
      return Status::Ok();
    }
  }
  Pose3 T_base_lidar;
  if (context_->sensorFrames().contains(e.sensor)) {
    auto T = context_->sensorFrames().T_base_sensor3(e.sensor, e.stamp);
    if (!T.ok()) return Status::Error("icp_3d '" + name_ + "': " + T.error());
    T_base_lidar = *T;
  }

  detail::StageClock clock;
  registration::Points points = registration::toPoints(*cloud);  // finite points only
  const double max2 = options_.max_range * options_.max_range;
  points.erase(std::remove_if(points.begin(), points.end(),
                              [max2](const Eigen::Vector3d& p) { return p.squaredNorm() > max2; }),
               points.end());
  auto prepared = registration::PreparedCloud::create(
      registration::voxelDownsample(points, options_.voxel),
      registration::PrepareOptions::forMethod(registration::Method::kGicp),
      "icp_3d keyframe " + detail::locationOf(e));
  if (!prepared.ok()) {
    stats_.prepare_s += clock.lap();
    detail::logger("plugin." + name_)->warn("{}: keyframe skipped: {}", name_, prepared.error());
    return Status::Ok();
  }
  Keyframe current{key, e.stamp, e.id,
                   std::make_shared<const registration::PreparedCloud>(std::move(prepared).value()),
                   ScanContext()};
  if (options_.scan_context)
    current.context = ScanContext(current.cloud->points(), ScanContextOptions());
  last_keyframe_pose_ = *pose;
  ++stats_.keyframes;

  stats_.prepare_s += clock.lap();
  const std::vector<Candidate> candidates = candidatesFor(current, *pose, T_base_lidar);
  stats_.search_s += clock.lap();
  for (const Candidate& c : candidates) {
    const Status s = verify(current, c, T_base_lidar);
    stats_.verify_s += clock.lap();
    if (!s) return s;
  }
  keyframes_.push_back(std::move(current));
  return Status::Ok();
}

void Icp3dPlugin::stop() {
  if (stats_.keyframes == 0) return;
  const double per = 1e3 / static_cast<double>(stats_.keyframes);
  detail::logger("plugin." + name_)
      ->info(
          "{}: {} keyframes, {} candidates, {} loops ({} by Scan Context), {} rejected; ms per "
          "keyframe: prepare {:.2f}, loop search {:.2f}, verify {:.2f}",
          name_, stats_.keyframes, stats_.candidates, stats_.loops, stats_.scan_context_loops,
          stats_.rejected, stats_.prepare_s * per, stats_.search_s * per, stats_.verify_s * per);
}

std::vector<Icp3dPlugin::Candidate> Icp3dPlugin::candidatesFor(const Keyframe& current,
                                                               const Pose3& pose,
                                                               const Pose3& T_base_lidar) const {
  std::vector<std::pair<double, Candidate>> by_pose;
  std::optional<Candidate> by_context;
  double best_context = options_.scan_context_threshold;
  for (std::size_t i = 0; i < keyframes_.size(); ++i) {
    const Keyframe& k = keyframes_[i];
    if (core::secondsBetween(k.stamp, current.stamp) < options_.min_time_gap) continue;
    auto old = basePose(k.key);
    if (!old.ok()) continue;
    // The guess T_lidarold_lidarnew from the current estimates.
    const Pose3 T_old_new = T_base_lidar.inverse() * old->between(pose) * T_base_lidar;
    const double d = T_old_new.translation().norm();
    if (d <= options_.loop_radius)
      by_pose.push_back({d, Candidate{i, Eigen::Isometry3d(T_old_new.matrix()), false}});
    if (options_.scan_context && !k.context.empty()) {
      const ScanContext::Match m = k.context.match(current.context);
      if (m.distance < best_context) {
        best_context = m.distance;
        Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
        guess.linear() = Eigen::AngleAxisd(m.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        by_context = Candidate{i, guess, true};
      }
    }
  }
  std::sort(by_pose.begin(), by_pose.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Candidate> out;
  for (const auto& [d, c] : by_pose) {
    if (static_cast<int>(out.size()) >= options_.max_candidates) break;
    out.push_back(c);
  }
  if (by_context && std::none_of(out.begin(), out.end(), [&](const Candidate& c) {
        return c.index == by_context->index;
      })) {
    out.push_back(*by_context);
  }
  return out;
}

Status Icp3dPlugin::verify(const Keyframe& current, const Candidate& c, const Pose3& T_base_lidar) {
  ++stats_.candidates;
  const Keyframe& old = keyframes_[c.index];
  registration::RegistrationOptions icp;
  icp.method = registration::Method::kGicp;
  icp.max_correspondence_distance = options_.max_correspondence_distance;
  icp.kernel = registration::Kernel::kCauchy;
  icp.kernel_scale = 2.0;
  // A coarse-to-fine gate: a wide first pass absorbs the guess's error (a
  // drifted estimate, or Scan Context's sector-wide yaw), the second is judged.
  registration::RegistrationOptions coarse = icp;
  coarse.max_correspondence_distance = std::max(3.0 * icp.max_correspondence_distance, 2.0);
  auto first = registration::align(*old.cloud, *current.cloud, c.guess, coarse);
  if (!first.ok()) {
    ++stats_.rejected;
    return Status::Ok();
  }
  auto r = registration::align(*old.cloud, *current.cloud, first->T_target_source, icp);
  if (!r.ok()) {
    ++stats_.rejected;
    return Status::Ok();
  }
  const bool good = r->converged && r->fitness >= options_.min_fitness &&
                    r->rmse <= options_.max_rmse && r->degenerate_directions == 0;
  if (!good) {
    ++stats_.rejected;
    detail::logger("plugin." + name_)
        ->debug(
            "{}: candidate {} -> {} rejected: converged {}, fitness {:.2f}, rmse {:.3f} m, "
            "{} degenerate directions",
            name_, old.stamp.toString(), current.stamp.toString(), r->converged, r->fitness,
            r->rmse, r->degenerate_directions);
    return Status::Ok();
  }
  // Lidar-frame result to base frames: T_bold_bnew = T_bl T_lold_lnew T_bl^-1,
  // its right-perturbation covariance through the adjoint of T_base_lidar.
  const Pose3 z =
      T_base_lidar * Pose3::fromMatrix(r->T_target_source.matrix()) * T_base_lidar.inverse();
  const Eigen::Matrix<double, 6, 6> Ad = T_base_lidar.Adjoint();
  Eigen::Matrix<double, 6, 6> cov = Ad * r->covariance * Ad.transpose();
  cov.diagonal().head<3>().array() +=
      options_.min_sigma_translation * options_.min_sigma_translation;
  cov.diagonal().tail<3>().array() += options_.min_sigma_rotation * options_.min_sigma_rotation;
  // BetweenPose3's rotation error is the quaternion vector part (half the
  // rotation vector): its block is scaled by 1/2 on each side.
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity();
  S.bottomRightCorner<3, 3>() *= 0.5;
  cov = S * cov * S;
  cov = 0.5 * (cov + cov.transpose());
  auto noise = core::NoiseModel::fromCovariance(cov);
  if (!noise.ok()) return Status::Error("icp_3d '" + name_ + "': " + noise.error());
  core::FactorMetadata meta;
  meta.plugin = name_;
  meta.time = core::TimeRange::between(old.stamp, current.stamp);
  meta.source_elements = {old.element, current.element};
  meta.loop_closure = true;
  if (Status s = context_->addFactor(std::make_shared<core::BetweenPose3Factor>(
                                         old.key, current.key, z, *noise, options_.robust),
                                     meta);
      !s) {
    return s;
  }
  ++stats_.loops;
  if (c.by_context) ++stats_.scan_context_loops;
  detail::logger("plugin." + name_)
      ->debug("{}: loop {} -> {} (fitness {:.2f}, rmse {:.3f} m{})", name_, old.stamp.toString(),
              current.stamp.toString(), r->fitness, r->rmse, c.by_context ? ", scan context" : "");
  return Status::Ok();
}

Status registerIcp3dPlugin(core::PluginRegistry& registry) {
  return registry.registerMeasurementPlugin(
      "icp_3d", detail::factoryOf<core::MeasurementPlugin, Icp3dPlugin>(),
      Icp3dOptions::schema().table());
}

}  // namespace omnimapper::plugins
