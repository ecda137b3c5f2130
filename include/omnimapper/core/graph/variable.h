// Variable: the value of one node of the factor graph (a pose, a point or a
// fixed-size vector), stored in its ambient parameter layout together with its
// type. The type fixes the manifold: ambient and tangent sizes and the
// retraction shared by every factor and backend.
//
// Layouts: Pose2 (x, y, theta); Pose3 (tx, ty, tz, qx, qy, qz, qw); Point2
// (x, y); Point3 (x, y, z); Vector (n values, n in [1, 15]).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"

namespace omnimapper::core {

enum class VariableKind : std::uint8_t { kPose2, kPose3, kPoint2, kPoint3, kVector };

/// The largest tangent dimension of any variable (keeps Jacobian buffers on the stack).
constexpr int kMaxVariableDim = 15;

struct VariableType {
  VariableKind kind = VariableKind::kPose2;
  int vector_dim = 0;  ///< only for kVector

  static constexpr VariableType pose2() { return {VariableKind::kPose2, 0}; }
  static constexpr VariableType pose3() { return {VariableKind::kPose3, 0}; }
  static constexpr VariableType point2() { return {VariableKind::kPoint2, 0}; }
  static constexpr VariableType point3() { return {VariableKind::kPoint3, 0}; }
  static constexpr VariableType vector(int n) { return {VariableKind::kVector, n}; }

  int ambientDim() const;
  int tangentDim() const;
  bool isPose() const { return kind == VariableKind::kPose2 || kind == VariableKind::kPose3; }
  std::string name() const;  ///< "Pose2", "Pose3", "Point2", "Point3", "Vector4"
  bool operator==(const VariableType& o) const {
    return kind == o.kind && (kind != VariableKind::kVector || vector_dim == o.vector_dim);
  }
  bool operator!=(const VariableType& o) const { return !(*this == o); }
};

/// x (+) delta into out (all three may alias except out/delta). Poses use
/// Pose2::retract / Pose3::retract; points and vectors add.
void retract(const VariableType& type, const double* x, const double* delta, double* out);
/// The delta with retract(x0, delta) == x.
void localCoordinates(const VariableType& type, const double* x0, const double* x, double* delta);
/// d localCoordinates(x0, x (+) eps) / d eps at eps = 0, a tangentDim x tangentDim
/// row-major matrix. Identity for points and vectors; for poses it carries the
/// rotation between x0 and x and the inverse right Jacobian of the rotation part.
void localCoordinatesJacobian(const VariableType& type, const double* x0, const double* x,
                              double* jacobian);

class Variable {
 public:
  Variable() = default;
  Variable(VariableType type, Eigen::VectorXd value);
  static Variable fromPose2(const Pose2& p);
  static Variable fromPose3(const Pose3& p);
  static Variable fromPoint2(const Eigen::Vector2d& p);
  static Variable fromPoint3(const Eigen::Vector3d& p);
  static Variable fromVector(const Eigen::VectorXd& v);

  const VariableType& type() const { return type_; }
  const Eigen::VectorXd& value() const { return value_; }
  Eigen::VectorXd& mutableValue() { return value_; }
  const double* data() const { return value_.data(); }
  double* data() { return value_.data(); }

  /// Typed views; CHECK-fails when the type does not match.
  Pose2 pose2() const;
  Pose3 pose3() const;
  Eigen::Vector2d point2() const;
  Eigen::Vector3d point3() const;

  /// False for NaN/Inf entries or a quaternion far from unit norm.
  bool isValid() const;

 private:
  VariableType type_;
  Eigen::VectorXd value_;
};

}  // namespace omnimapper::core
