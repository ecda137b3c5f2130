// Plane landmark factors (docs/plane_frames.md): a pose-plane measurement
// and the landmark-landmark "virtual measurements" between planes and points.
//
// Planes are Plane3 variables pi = (n, d): the points p with n . p + d = 0,
// in the world frame, n a unit normal, d in metres (variable.h). A Plane3
// and its negation (-n, -d) are the same set; every factor below fixes the
// orientation it compares at construction (a `sign` or a measurement whose
// normal the plugin has oriented like the landmark), so its error is smooth.
//
// Normal errors are projections onto the tangent basis B(.) of a fixed
// normal (planeTangentBasis), the construction of GTSAM's
// Unit3::errorVector; to first order they are the angle in radians.
//
// Pose3 keys only (plane landmarks live in 3D maps). All factors are
// immutable and thread-safe (factor.h).
#pragma once

#include <Eigen/Core>

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

/// A plane observed from a pose: z = (n_b, d_b) in the base frame of the pose
/// (the plugin moves the sensor-frame fit into the base with T_base_sensor),
/// oriented like the landmark seen from that pose. With T_world_base = (R, t)
/// the landmark predicts n_p = R^T n_w, d_p = d_w + n_w . t, and
///   e = [ B(n_b)^T n_p ; d_p - d_b ]   (3: normal in rad, offset in m).
/// Noise: the 3x3 covariance of z in those coordinates (PlaneFit::covariance).
class PosePlaneFactor : public Factor {
 public:
  PosePlaneFactor(Key pose, Key plane, const Eigen::Vector4d& z_base, NoiseModel noise,
                  RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PosePlane3"; }
  const Eigen::Vector4d& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  Eigen::Vector4d z_;
  Eigen::Matrix<double, 3, 2> B_;  ///< planeTangentBasis(z normal)
};

/// Two planes at right angles: e = n_a . n_b (1, ~ the angle error in rad).
class PlanePerpendicularFactor : public Factor {
 public:
  PlanePerpendicularFactor(Key a, Key b, NoiseModel noise, RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PlanePerpendicular"; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;
};

/// Two parallel planes: e = n_a x (s n_b) (3, rank 2: its norm is the sine of
/// the angle), s = +1 or -1 the relative orientation chosen when the factor
/// was proposed (so facing walls of a corridor are parallel too).
class PlaneParallelFactor : public Factor {
 public:
  PlaneParallelFactor(Key a, Key b, double sign, NoiseModel noise,
                      RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PlaneParallel"; }
  double sign() const { return s_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  double s_;
};

/// Two landmarks that are one plane: e = [n_a x (s n_b) ; d_a - s d_b]
/// (4: normal rank 2 as PlaneParallelFactor, then the offset in m).
class PlaneCoplanarFactor : public Factor {
 public:
  PlaneCoplanarFactor(Key a, Key b, double sign, NoiseModel noise,
                      RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PlaneCoplanar"; }
  double sign() const { return s_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  double s_;
};

/// A Point3 landmark on a plane: e = n . p + d (1, signed distance in m).
class PointOnPlaneFactor : public Factor {
 public:
  PointOnPlaneFactor(Key point, Key plane, NoiseModel noise, RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "PointOnPlane3"; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;
};

}  // namespace omnimapper::core
