// Pose-to-point landmark factors: a landmark point l (world frame) observed
// as z in the sensor frame of a pose,
//   e = T_base_sensor^-1 * (T_world_base^-1 * l) - z,
// with T_base_sensor a fixed extrinsic (identity by default). Metres.
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

class PosePointFactor2 : public Factor {
 public:
  PosePointFactor2(Key pose, Key point, const Eigen::Vector2d& z_sensor, NoiseModel noise,
                   const Pose2& T_base_sensor = Pose2(), RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PosePoint2"; }
  const Eigen::Vector2d& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  Eigen::Vector2d z_;
  Pose2 T_base_sensor_;
};

class PosePointFactor3 : public Factor {
 public:
  PosePointFactor3(Key pose, Key point, const Eigen::Vector3d& z_sensor, NoiseModel noise,
                   const Pose3& T_base_sensor = Pose3(), RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PosePoint3"; }
  const Eigen::Vector3d& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  Eigen::Vector3d z_;
  Pose3 T_base_sensor_;
};

}  // namespace omnimapper::core
