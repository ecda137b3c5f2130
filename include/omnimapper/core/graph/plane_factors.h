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

/// Plane landmarks a and b with parallel normals, n_a = s n_b, and for the
/// coplanar factor also the same offset: e = [n_a x (s n_b) ; d_a - s d_b]
/// (3 rows, rank 2: the norm of the normal part is the sine of the angle;
/// then the offset in m). s = +1 or -1 is the relative orientation chosen
/// when the factor was proposed (so facing walls of a corridor are parallel
/// too); another sign is a broken invariant (OMNIMAPPER_CHECK), as is a noise
/// model of another dimension than the rows.
class SignedPlanePairFactor : public Factor {
 public:
  std::string typeName() const override { return type_name_; }
  double sign() const { return s_; }
  /// Whether the offset row d_a - s d_b follows the normal rows (coplanar).
  bool comparesOffset() const { return compares_offset_; }

 protected:
  /// `type_name`: a string literal ("PlaneParallel"), also naming the factor
  /// in the noise-dimension check.
  SignedPlanePairFactor(const char* type_name, bool compares_offset, Key a, Key b, double sign,
                        NoiseModel noise, RobustKernel kernel);
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  const char* type_name_;
  bool compares_offset_;
  double s_;
};

/// Two parallel planes (3 rows: the normal part of SignedPlanePairFactor).
class PlaneParallelFactor final : public SignedPlanePairFactor {
 public:
  PlaneParallelFactor(Key a, Key b, double sign, NoiseModel noise,
                      RobustKernel kernel = RobustKernel());
};

/// Two landmarks that are one plane (4 rows: normal, then offset in m).
class PlaneCoplanarFactor final : public SignedPlanePairFactor {
 public:
  PlaneCoplanarFactor(Key a, Key b, double sign, NoiseModel noise,
                      RobustKernel kernel = RobustKernel());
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
