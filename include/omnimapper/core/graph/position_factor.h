// PositionFactor: an absolute position measurement of a point rigidly
// attached to a pose (a GPS antenna with lever arm), in the world frame.
//
//   3D: e = t + R * lever - z   (pose is T_world_base, lever in the base frame, metres)
//   2D: e = t + R * lever - z   (Pose2 and a 2D lever arm)
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

class PositionFactor3 : public Factor {
 public:
  PositionFactor3(Key pose, const Eigen::Vector3d& z_world, const Eigen::Vector3d& lever_base,
                  NoiseModel noise, RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "Position3"; }
  const Eigen::Vector3d& measurement() const { return z_; }
  const Eigen::Vector3d& leverArm() const { return lever_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  Eigen::Vector3d z_;
  Eigen::Vector3d lever_;
};

class PositionFactor2 : public Factor {
 public:
  PositionFactor2(Key pose, const Eigen::Vector2d& z_world, const Eigen::Vector2d& lever_base,
                  NoiseModel noise, RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "Position2"; }
  const Eigen::Vector2d& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  Eigen::Vector2d z_;
  Eigen::Vector2d lever_;
};

}  // namespace omnimapper::core
