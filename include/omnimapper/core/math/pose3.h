// Pose3: a rigid transform in space, SE(3).
//
// Frames: a Pose3 named T_a_b maps points from frame b into frame a. Units:
// metres and radians. The rotation is a unit quaternion (Eigen's order inside:
// x, y, z, w in coeffs()). Tangent vectors are ordered (rho, phi), translation
// first, matching g2o's EDGE_SE3:QUAT information layout.
//
// Ambient storage used by the backend: 7 doubles (tx, ty, tz, qx, qy, qz, qw).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "omnimapper/core/math/so3.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

class Pose3 {
 public:
  using Tangent = Vector6d;
  using Jacobian = Matrix6d;
  using Point = Eigen::Vector3d;  ///< what the pose acts on (metres)
  static constexpr int kPointDim = 3;
  static constexpr int kAmbientDim = 7;
  static constexpr int kTangentDim = 6;

  Pose3() = default;
  /// The quaternion is normalised.
  Pose3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : q_(q.normalized()), t_(t) {}
  Pose3(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : q_(Eigen::Quaterniond(r).normalized()), t_(t) {}
  /// From the ambient layout (tx, ty, tz, qx, qy, qz, qw).
  static Pose3 fromArray(const double* p) {
    return Pose3(Eigen::Quaterniond(p[6], p[3], p[4], p[5]), Eigen::Vector3d(p[0], p[1], p[2]));
  }
  void toArray(double* p) const {
    p[0] = t_.x();
    p[1] = t_.y();
    p[2] = t_.z();
    p[3] = q_.x();
    p[4] = q_.y();
    p[5] = q_.z();
    p[6] = q_.w();
  }
  /// From a 4x4 homogeneous matrix (the rotation block is re-orthonormalised).
  static Pose3 fromMatrix(const Eigen::Matrix4d& m) {
    return Pose3(Eigen::Matrix3d(m.topLeftCorner<3, 3>()), Eigen::Vector3d(m.topRightCorner<3, 1>()));
  }

  const Eigen::Quaterniond& rotation() const { return q_; }
  Eigen::Matrix3d rotationMatrix() const { return q_.toRotationMatrix(); }
  const Eigen::Vector3d& translation() const { return t_; }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotationMatrix();
    m.topRightCorner<3, 1>() = t_;
    return m;
  }

  Pose3 operator*(const Pose3& o) const { return Pose3(q_ * o.q_, t_ + q_ * o.t_); }
  Pose3 inverse() const {
    const Eigen::Quaterniond qi = q_.conjugate();
    return Pose3(qi, -(qi * t_));
  }
  /// this^-1 * o.
  Pose3 between(const Pose3& o) const {
    const Eigen::Quaterniond qi = q_.conjugate();
    return Pose3(qi * o.q_, qi * (o.t_ - t_));
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return t_ + q_ * p; }
  Eigen::Vector3d transformTo(const Eigen::Vector3d& p) const { return q_.conjugate() * (p - t_); }

  /// Group exponential of a twist (rho, phi).
  static Pose3 Exp(const Tangent& xi);
  /// Group logarithm (rho, phi), inverse of Exp for angles below pi.
  Tangent Log() const;
  /// Adjoint in (rho, phi) order: [R, hat(t) R; 0, R].
  Jacobian Adjoint() const;

  /// The retraction used by the optimiser: (R Exp(d_phi), t + R d_rho), i.e.
  /// right multiplication by the decoupled increment (Exp(d_phi), d_rho).
  Pose3 retract(const Tangent& d) const {
    return Pose3(q_ * expQuaternion(d.tail<3>()), t_ + q_ * d.head<3>());
  }
  /// Inverse of retract.
  Tangent localCoordinates(const Pose3& o) const {
    Tangent d;
    d.head<3>() = q_.conjugate() * (o.t_ - t_);
    d.tail<3>() = logQuaternion(q_.conjugate() * o.q_);
    return d;
  }

  bool isApprox(const Pose3& o, double tol = 1e-9) const {
    return (t_ - o.t_).norm() <= tol && logQuaternion(q_.conjugate() * o.q_).norm() <= tol;
  }
  std::string toString() const;

 private:
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

/// Geodesic interpolation a * Exp(alpha * Log(a^-1 b)).
Pose3 interpolate(const Pose3& a, const Pose3& b, double alpha);
/// The pose at time t between (t0, a) and (t1, b) (extrapolates outside). Requires t0 != t1.
Pose3 interpolate(Timestamp t0, const Pose3& a, Timestamp t1, const Pose3& b, Timestamp t);

}  // namespace omnimapper::core
