// KISS-ICP-style lidar odometry (Vizzo et al., RA-L 2023). The section and
// equation numbers below refer to that paper.
#include "omnimapper/plugins/lidar_odometry_pipeline.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "omnimapper/plugins/vocabulary.h"
#include "omnimapper/registration/voxel_grid.h"
#include "stage_clock.h"

namespace omnimapper::plugins {

using registration::Points;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// The constant-velocity motion over a fraction `s` of one scan interval:
// Exp(s * Log(delta)), on SE(3) through the rotation vector and a linear
// translation (the sweep is short, the error of the decoupled form is below
// the lidar's noise).
Eigen::Isometry3d scaleMotion(const Eigen::Isometry3d& delta, double s) {
  const Eigen::AngleAxisd aa(delta.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(aa.angle() * s, aa.axis()).toRotationMatrix();
  out.translation() = s * delta.translation();
  return out;
}

double rotationAngle(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
}

}  // namespace

Status LidarOdometryPipelineOptions::validate() const {
  const auto bad = [](const std::string& key, double v, const std::string& want) {
    return Status::Error("lidar_odometry: " + key + " = " + num(v) + " must be " + want);
  };
  if (!(max_range > 0.0) || !std::isfinite(max_range)) return bad("max_range", max_range, "> 0");
  if (!(min_range >= 0.0) || !(min_range < max_range)) {
    return bad("min_range", min_range, ">= 0 and < max_range (" + num(max_range) + ")");
  }
  if (!(voxel_size >= 0.0) || !std::isfinite(voxel_size)) {
    return bad("voxel_size", voxel_size, ">= 0 (0: max_range / 100)");
  }
  if (max_points_per_voxel < 1) return bad("max_points_per_voxel", max_points_per_voxel, ">= 1");
  if (!(initial_threshold > 0.0)) return bad("initial_threshold", initial_threshold, "> 0");
  if (!(min_motion >= 0.0)) return bad("min_motion", min_motion, ">= 0");
  if (max_iterations < 1) return bad("max_iterations", max_iterations, ">= 1");
  if (icp_method == registration::Method::kGicp) {
    return Status::Error("lidar_odometry: icp_method must be point_to_point or point_to_plane");
  }
  if (!(planarity_ratio > 0.0 && planarity_ratio < 1.0)) {
    return bad("planarity_ratio", planarity_ratio, "in (0, 1)");
  }
  if (!(convergence > 0.0)) return bad("convergence", convergence, "> 0");
  if (!(std::abs(vertical_angle_correction_deg) <= 5.0)) {
    return bad("vertical_angle_correction_deg", vertical_angle_correction_deg, "within [-5, 5]");
  }
  return Status::Ok();
}

Eigen::Vector3d correctVerticalAngle(const Eigen::Vector3d& p, double angle_rad) {
  // Rotate about the horizontal axis perpendicular to the point's direction:
  // z x p points along that axis (the sign makes a positive angle raise the
  // point), so points are tilted up or down as if the beam's elevation were
  // off by angle_rad.
  const Eigen::Vector3d axis = p.cross(Eigen::Vector3d::UnitZ());
  const double n = axis.norm();
  if (n < 1e-9) return p;  // straight up or down: no horizontal direction
  return Eigen::AngleAxisd(angle_rad, axis / n) * p;
}

LidarOdometryPipeline::LidarOdometryPipeline(const LidarOdometryPipelineOptions& options)
    : options_(options), map_([&options] {
        registration::VoxelHashMapOptions m;
        m.voxel_size = options.voxel();
        m.max_points_per_voxel =
            static_cast<std::size_t>(std::max(1, options.max_points_per_voxel));
        m.max_range = options.max_range;
        m.normals = options.icp_method == registration::Method::kPointToPlane;
        m.planarity_ratio = options.planarity_ratio;
        return m;
      }()) {}

Eigen::Isometry3d LidarOdometryPipeline::prediction() const {
  // Constant velocity (Sec. III-A): the last relative motion applied again.
  if (poses_.size() < 2) return Eigen::Isometry3d::Identity();
  return poses_[poses_.size() - 2].inverse() * poses_.back();
}

double LidarOdometryPipeline::threshold() const {
  // Sec. III-D, eq. (7): sigma is the RMS of the model deviations seen so far.
  if (model_samples_ == 0) return options_.initial_threshold;
  return std::sqrt(model_sse_ / static_cast<double>(model_samples_));
}

void LidarOdometryPipeline::updateThreshold(const Eigen::Isometry3d& deviation) {
  // Eq. (6): the deviation's translation plus the arc its rotation sweeps at
  // max_range bounds how far a point can move between prediction and truth.
  const double theta = rotationAngle(deviation.linear());
  const double error =
      deviation.translation().norm() + 2.0 * options_.max_range * std::sin(theta / 2.0);
  if (error > options_.min_motion) {
    model_sse_ += error * error;
    ++model_samples_;
  }
}

Points LidarOdometryPipeline::preprocess(const Points& scan, const Eigen::Isometry3d& delta) const {
  const double correction = options_.vertical_angle_correction_deg * kPi / 180.0;
  const double min2 = options_.min_range * options_.min_range;
  const double max2 = options_.max_range * options_.max_range;
  Points out;
  out.reserve(scan.size());
  for (const Eigen::Vector3d& raw : scan) {
    if (!raw.allFinite()) continue;
    const double r2 = raw.squaredNorm();
    if (r2 < min2 || r2 > max2) continue;
    Eigen::Vector3d p = correction != 0.0 ? correctVerticalAngle(raw, correction) : raw;
    if (options_.deskew) {
      // Azimuth -> time within the sweep: a counter-clockwise sweep that
      // starts and ends behind the sensor (azimuth pi) and ends at the stamp,
      // s in [0, 1). The point is moved to the end-of-sweep frame by the
      // motion still to come after it: T(s -> 1) = scale(delta, s)^-1 * delta.
      const double azimuth = std::atan2(p.y(), p.x());  // (-pi, pi]
      const double s = (azimuth + kPi) / (2.0 * kPi);
      p = (scaleMotion(delta, 1.0 - s).inverse()) * p;
    }
    out.push_back(p);
  }
  return out;
}

Result<LidarOdometryStep> LidarOdometryPipeline::registerScan(const Points& scan,
                                                              core::Timestamp stamp) {
  if (!stamps_.empty() && !(stamps_.back() < stamp)) {
    return Status::Error("lidar_odometry: scan stamps must increase (" + stamp.toString() +
                         " after " + stamps_.back().toString() + ")");
  }
  LidarOdometryStageTimes times;
  detail::StageClock clock;
  const Eigen::Isometry3d delta = prediction();
  const Points cropped = preprocess(scan, delta);
  times.preprocess = clock.lap();
  const double voxel = options_.voxel();
  // Sec. III-B: the map receives a fine grid, ICP a coarse one.
  Points frame = registration::voxelDownsample(cropped, 0.5 * voxel);
  const Points source = registration::voxelDownsample(frame, 1.5 * voxel);
  times.downsample = clock.lap();
  if (source.size() < options_.min_points) {
    return Status::Error("lidar_odometry: only " + std::to_string(source.size()) +
                         " points after cropping to [" + num(options_.min_range) + ", " +
                         num(options_.max_range) + "] m and voxelising (at least " +
                         std::to_string(options_.min_points) + " needed; " +
                         std::to_string(scan.size()) + " in the scan)");
  }

  LidarOdometryStep step;
  step.threshold = threshold();
  const Eigen::Isometry3d last = poses_.empty() ? Eigen::Isometry3d::Identity() : poses_.back();
  const Eigen::Isometry3d predicted = last * delta;
  Eigen::Isometry3d pose = predicted;
  if (map_.empty()) {
    step.first = true;
  } else {
    registration::RegistrationOptions icp;
    icp.method = options_.icp_method;
    icp.solver = registration::Solver::kGaussNewton;
    // Sec. III-D: correspondences up to 3 sigma; the search covers the 27
    // voxels around a point, so it cannot reach farther than one voxel.
    icp.max_correspondence_distance = std::min(3.0 * step.threshold, voxel);
    // Eq. (5): Geman-McClure rho(e) = (e^2 / 2) / (kappa + e^2) with
    // kappa = sigma / 3 (m^2 in the paper's units); our kernel is written
    // with s^2 in kappa's place.
    icp.kernel = registration::Kernel::kGemanMcClure;
    icp.kernel_scale = std::sqrt(step.threshold / 3.0);
    icp.max_iterations = options_.max_iterations;
    icp.translation_epsilon = options_.convergence;
    icp.rotation_epsilon = options_.convergence;
    auto aligned = registration::alignToMap(map_, source, predicted, icp, options_.min_points);
    if (!aligned.ok()) return aligned.status();
    pose = aligned->T_target_source;
    step.covariance = aligned->covariance;
    step.fitness = aligned->fitness;
    step.iterations = aligned->iterations;
    updateThreshold(predicted.inverse() * pose);
  }
  times.registration = clock.lap();
  map_.update(registration::transformPoints(pose, frame), pose.translation());
  times.map_update = clock.lap();
  step.times = times;
  poses_.push_back(pose);
  stamps_.push_back(stamp);
  step.T_odom_lidar = pose;
  step.map_points = map_.size();
  step.frame = std::move(frame);
  return step;
}

}  // namespace omnimapper::plugins
