// Variable: the value of one node of the factor graph (a pose, a point or a
// fixed-size vector), stored in its ambient parameter layout together with its
// type. The type fixes the manifold: ambient and tangent sizes and the
// retraction shared by every factor and backend.
//
// Layouts: Pose2 (x, y, theta); Pose3 (tx, ty, tz, qx, qy, qz, qw); Point2
// (x, y); Point3 (x, y, z); Vector (n values, n in [1, 15]); Plane3 (nx, ny,
// nz, d): the plane {p : n . p + d = 0} in the frame of the variable's owner
// (world for landmarks), n a unit normal, d in metres. Plane3 has 3 tangent
// dimensions (docs/plane_frames.md): two on the normal sphere S^2 through the
// exponential map in a fixed orthonormal basis of the tangent plane at n
// (planeTangentBasis), one additive on d.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"

namespace omnimapper::core {

enum class VariableKind : std::uint8_t { kPose2, kPose3, kPoint2, kPoint3, kVector, kPlane3 };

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
  static constexpr VariableType plane3() { return {VariableKind::kPlane3, 0}; }

  int ambientDim() const;
  int tangentDim() const;
  bool isPose() const { return kind == VariableKind::kPose2 || kind == VariableKind::kPose3; }
  std::string name() const;  ///< "Pose2", "Pose3", "Point2", "Point3", "Vector4", "Plane3"
  bool operator==(const VariableType& o) const {
    return kind == o.kind && (kind != VariableKind::kVector || vector_dim == o.vector_dim);
  }
  bool operator!=(const VariableType& o) const { return !(*this == o); }
};

/// x (+) delta into out (all three may alias except out/delta). Poses use
/// Pose2::retract / Pose3::retract; points and vectors add; Plane3 moves the
/// normal along the great circle exp_n(B(n) delta[0..1]) and adds delta[2] to d.
void retract(const VariableType& type, const double* x, const double* delta, double* out);
/// The delta with retract(x0, delta) == x.
void localCoordinates(const VariableType& type, const double* x0, const double* x, double* delta);
/// d localCoordinates(x0, x (+) eps) / d eps at eps = 0, a tangentDim x tangentDim
/// row-major matrix. Identity for points and vectors; for poses it carries the
/// rotation between x0 and x and the inverse right Jacobian of the rotation part;
/// for Plane3 it is B(n0)^T dLog_{n0}(n)/dn B(n) on the normal block and 1 on d.
void localCoordinatesJacobian(const VariableType& type, const double* x0, const double* x,
                              double* jacobian);

/// The fixed orthonormal basis [b1 b2] (3x2) of the tangent plane of S^2 at the
/// unit vector n used by the Plane3 retraction: b1 = normalize(e x n) with e the
/// axis of n's smallest-magnitude component, b2 = n x b1. Deterministic in n.
Eigen::Matrix<double, 3, 2> planeTangentBasis(const Eigen::Vector3d& n);

class Variable {
 public:
  Variable() = default;
  Variable(VariableType type, Eigen::VectorXd value);
  static Variable fromPose2(const Pose2& p);
  static Variable fromPose3(const Pose3& p);
  static Variable fromPoint2(const Eigen::Vector2d& p);
  static Variable fromPoint3(const Eigen::Vector3d& p);
  static Variable fromVector(const Eigen::VectorXd& v);
  /// The plane n . p + d = 0; normalises n (CHECK-fails on a zero normal).
  static Variable fromPlane3(const Eigen::Vector3d& n, double d);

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
  /// (nx, ny, nz, d) of a Plane3.
  Eigen::Vector4d plane3() const;

  /// False for NaN/Inf entries, a quaternion or plane normal far from unit norm.
  bool isValid() const;

 private:
  VariableType type_;
  Eigen::VectorXd value_;
};

}  // namespace omnimapper::core
