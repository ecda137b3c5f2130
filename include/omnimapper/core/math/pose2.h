// Pose2: a rigid transform in the plane, SE(2).
//
// Frames: a Pose2 named T_a_b maps points from frame b into frame a:
// p_a = T_a_b * p_b. Units: metres and radians; theta is kept in (-pi, pi].
// Tangent vectors are ordered (x, y, theta), translation first, matching g2o's
// EDGE_SE2 information layout.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "omnimapper/core/math/so3.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

class Pose2 {
 public:
  using Tangent = Eigen::Vector3d;
  using Jacobian = Eigen::Matrix3d;
  using Point = Eigen::Vector2d;  ///< what the pose acts on (metres)
  static constexpr int kPointDim = 2;
  static constexpr int kAmbientDim = 3;  ///< stored as (x, y, theta)
  static constexpr int kTangentDim = 3;

  Pose2() = default;
  Pose2(double x, double y, double theta) : t_(x, y), theta_(wrapAngle(theta)) {}
  Pose2(const Eigen::Vector2d& t, double theta) : t_(t), theta_(wrapAngle(theta)) {}
  /// From the ambient parameter layout (x, y, theta).
  static Pose2 fromArray(const double* p) { return Pose2(p[0], p[1], p[2]); }
  void toArray(double* p) const {
    p[0] = t_.x();
    p[1] = t_.y();
    p[2] = theta_;
  }

  double x() const { return t_.x(); }
  double y() const { return t_.y(); }
  double theta() const { return theta_; }
  const Eigen::Vector2d& translation() const { return t_; }
  Eigen::Matrix2d rotationMatrix() const {
    const double c = std::cos(theta_), s = std::sin(theta_);
    Eigen::Matrix2d r;
    r << c, -s, s, c;
    return r;
  }
  Eigen::Matrix3d matrix() const {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    m.topLeftCorner<2, 2>() = rotationMatrix();
    m.topRightCorner<2, 1>() = t_;
    return m;
  }

  Pose2 operator*(const Pose2& o) const {
    return Pose2(t_ + rotationMatrix() * o.t_, theta_ + o.theta_);
  }
  Pose2 inverse() const { return Pose2(-(rotationMatrix().transpose() * t_), -theta_); }
  /// this^-1 * o, without forming the inverse.
  Pose2 between(const Pose2& o) const {
    return Pose2(rotationMatrix().transpose() * (o.t_ - t_), o.theta_ - theta_);
  }
  /// Maps a point from the source frame into the target frame.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return t_ + rotationMatrix() * p; }
  /// Maps a point from the target frame back into the source frame (inverse action).
  Eigen::Vector2d transformTo(const Eigen::Vector2d& p) const {
    return rotationMatrix().transpose() * (p - t_);
  }

  /// Group exponential of a twist (vx, vy, omega).
  static Pose2 Exp(const Tangent& xi);
  /// Group logarithm, inverse of Exp for |theta| < pi.
  Tangent Log() const;
  /// Adjoint so that T * Exp(xi) == Exp(Ad(T) xi) * T.
  Jacobian Adjoint() const;

  /// The retraction used by the optimiser: x (+) d = (t + R d_t, theta + d_theta),
  /// i.e. right multiplication by the decoupled increment (R(d_theta), d_t).
  Pose2 retract(const Tangent& d) const {
    return Pose2(t_ + rotationMatrix() * d.head<2>(), theta_ + d.z());
  }
  /// Inverse of retract: the d with this->retract(d) == o.
  Tangent localCoordinates(const Pose2& o) const {
    Tangent d;
    d.head<2>() = rotationMatrix().transpose() * (o.t_ - t_);
    d.z() = wrapAngle(o.theta_ - theta_);
    return d;
  }

  bool isApprox(const Pose2& o, double tol = 1e-9) const {
    return (t_ - o.t_).norm() <= tol && std::abs(wrapAngle(theta_ - o.theta_)) <= tol;
  }
  std::string toString() const;

 private:
  Eigen::Vector2d t_ = Eigen::Vector2d::Zero();
  double theta_ = 0.0;
};

/// Geodesic interpolation a * Exp(alpha * Log(a^-1 b)); alpha in [0, 1] gives
/// the constant-twist path from a (alpha = 0) to b (alpha = 1).
Pose2 interpolate(const Pose2& a, const Pose2& b, double alpha);
/// Interpolates the pose at time t between (t0, a) and (t1, b); t outside
/// [t0, t1] extrapolates along the same twist. Requires t0 != t1.
Pose2 interpolate(Timestamp t0, const Pose2& a, Timestamp t1, const Pose2& b, Timestamp t);

}  // namespace omnimapper::core
