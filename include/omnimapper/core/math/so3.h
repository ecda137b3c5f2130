// SO(3) helpers on Eigen: hat, exponential and logarithm on unit quaternions,
// and the right Jacobian of SO(3) with its inverse.
//
// Conventions: a rotation vector phi (radians, axis * angle) maps to the
// rotation Exp(phi); Jr(phi) satisfies Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d)
// (Sola, Deray, Atchuthan, "A micro Lie theory", arXiv:1812.01537, eq. 143).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace omnimapper::core {

/// Skew-symmetric matrix with hat(a) * b == a.cross(b).
inline Eigen::Matrix3d hat(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

/// Exp map of SO(3) as a unit quaternion. Exact for all angles; uses the
/// Taylor series of sin(x/2)/x below 1e-8 rad where the closed form loses
/// precision.
inline Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  double real;
  double imag_factor;
  if (theta_sq < 1e-16) {
    real = 1.0 - theta_sq / 8.0;
    imag_factor = 0.5 - theta_sq / 48.0;
  } else {
    const double theta = std::sqrt(theta_sq);
    real = std::cos(0.5 * theta);
    imag_factor = std::sin(0.5 * theta) / theta;
  }
  return Eigen::Quaterniond(real, imag_factor * phi.x(), imag_factor * phi.y(),
                            imag_factor * phi.z());
}

/// Log map of SO(3) from a unit quaternion, angle in [0, pi]. The sign of q
/// does not matter (q and -q give the same rotation vector).
inline Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-10) {
    // atan2(s, w) / s -> 1 / w as s -> 0; second-order term keeps exp(log) tight.
    return (2.0 / q.w()) * (1.0 - sin_half * sin_half / (3.0 * q.w() * q.w())) * v;
  }
  const double half_angle = std::atan2(sin_half, q.w());
  return (2.0 * half_angle / sin_half) * v;
}

/// Right Jacobian of SO(3) (micro Lie theory eq. 143).
inline Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const Eigen::Matrix3d W = hat(phi);
  if (theta_sq < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  const double theta = std::sqrt(theta_sq);
  // 1 - cos = 2 sin^2(theta/2) avoids the cancellation just above the Taylor branch.
  const double s = std::sin(0.5 * theta);
  return Eigen::Matrix3d::Identity() - 2.0 * s * s / theta_sq * W +
         (theta - std::sin(theta)) / (theta_sq * theta) * W * W;
}

/// Inverse of the right Jacobian of SO(3) (micro Lie theory eq. 144).
inline Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const Eigen::Matrix3d W = hat(phi);
  if (theta_sq < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 12.0;
  const double theta = std::sqrt(theta_sq);
  return Eigen::Matrix3d::Identity() + 0.5 * W +
         (1.0 / theta_sq - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta))) * W * W;
}

/// The rotation angle of a unit quaternion, in [0, pi] (q and -q alike):
/// 2 atan2(|v|, |w|), accurate near 0 and pi where acos(|w|) is not.
inline double rotationAngle(const Eigen::Quaterniond& q) {
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

}  // namespace omnimapper::core
