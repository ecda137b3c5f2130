#include "omnimapper/sim/odometry_drift.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "omnimapper/io/carmen_log.h"

namespace omnimapper::sim {

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string headerComment(const std::string& name, const OdometryDriftOptions& o) {
  std::ostringstream out;
  out << "# omnimapper perturb-odometry " << name << " --seed " << o.seed << " --scale-error "
      << o.scale_error << " --rotation-scale-error " << o.rotation_scale_error
      << " --heading-drift " << o.heading_drift_deg_per_m << " --sigma-translation "
      << o.sigma_translation << " --sigma-rotation " << o.sigma_rotation_deg << "\n";
  return out.str();
}

// The ODOM line that carries the perturbed pose of `laser`, at its stamps.
io::CarmenMessage odomLineFor(const io::CarmenMessage& laser, const core::Pose2& pose) {
  io::CarmenMessage odom;
  odom.type = io::CarmenMessage::Type::kOdom;
  odom.tag = "ODOM";
  odom.odom = pose;
  odom.ipc_timestamp = laser.ipc_timestamp;
  odom.hostname = laser.hostname;
  odom.logger_timestamp = laser.logger_timestamp;
  return odom;
}

}  // namespace

core::Status OdometryDriftOptions::validate() const {
  struct Check {
    const char* name;
    double value, lo, hi;
  };
  const Check checks[] = {
      {"scale_error", scale_error, -Limits::kMaxScaleError, Limits::kMaxScaleError},
      {"rotation_scale_error", rotation_scale_error, -Limits::kMaxScaleError,
       Limits::kMaxScaleError},
      {"heading_drift_deg_per_m", heading_drift_deg_per_m, -Limits::kMaxHeadingDriftDegPerM,
       Limits::kMaxHeadingDriftDegPerM},
      {"sigma_translation", sigma_translation, 0.0, Limits::kMaxSigmaTranslation},
      {"sigma_rotation_deg", sigma_rotation_deg, 0.0, Limits::kMaxSigmaRotationDeg}};
  for (const Check& c : checks) {
    if (std::isfinite(c.value) && c.value >= c.lo && c.value <= c.hi) continue;
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "odometry drift: %s is %g, expected a finite number in [%g, %g]", c.name, c.value,
                  c.lo, c.hi);
    return core::Status::Error(buf);
  }
  return core::Status::Ok();
}

OdometryDrift::OdometryDrift(const OdometryDriftOptions& options)
    : options_(options), rng_(options.seed) {}

core::Pose2 OdometryDrift::next(const core::Pose2& reference) {
  core::Pose2 perturbed = reference;
  if (last_reference_) {
    const OdometryDriftOptions& o = options_;
    const core::Pose2 step = last_reference_->between(reference);
    const double d = step.translation().norm();
    path_m_ += d;
    const double sd = std::sqrt(d);
    // Drawn y before x: the order in which GCC evaluated the Vector2d
    // arguments of earlier versions, so a seed keeps giving the same log.
    const double noise_y = unit_(rng_);
    const double noise_x = unit_(rng_);
    const Eigen::Vector2d t = step.translation() * (1.0 + o.scale_error) +
                              o.sigma_translation * sd * Eigen::Vector2d(noise_x, noise_y);
    const double th = step.theta() * (1.0 + o.rotation_scale_error) +
                      o.heading_drift_deg_per_m * kDeg * d +
                      o.sigma_rotation_deg * kDeg * sd * unit_(rng_);
    perturbed = last_perturbed_ * core::Pose2(t, th);
  }
  last_reference_ = reference;
  last_perturbed_ = perturbed;
  ++steps_;
  return perturbed;
}

core::Pose2 OdometryDrift::endError() const {
  return last_reference_ ? last_reference_->between(last_perturbed_) : core::Pose2();
}

core::Result<PerturbedLog> perturbCarmenLog(const std::string& text, const std::string& name,
                                            const OdometryDriftOptions& options) {
  if (core::Status s = options.validate(); !s) return s;
  const io::CarmenLaserGeometry geometry;
  OdometryDrift drift(options);
  PerturbedLog result;
  std::ostringstream out;
  out << headerComment(name, options);
  std::istringstream in(text);
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (io::isCarmenComment(line)) {
      out << line << "\n";
      continue;
    }
    auto m = io::parseCarmenLine(line, geometry, name + ":" + std::to_string(line_no) + ": ");
    if (!m.ok()) return m.status();
    if (m->type == io::CarmenMessage::Type::kOdom) {
      ++result.replaced_odom;
      continue;
    }
    if (!m->isLaser()) {
      out << line << "\n";
      continue;
    }
    const core::Pose2 perturbed = drift.next(m->laser_pose);
    out << io::formatCarmenLine(odomLineFor(*m, perturbed)) << "\n";
    m->laser_pose = perturbed;
    m->odom = perturbed;
    out << io::formatCarmenLine(*m) << "\n";
  }
  result.text = out.str();
  result.lasers = drift.steps();
  result.path_m = drift.pathLength();
  result.end_error = drift.endError();
  return result;
}

}  // namespace omnimapper::sim
