#include "omnimapper/core/math/pose3.h"

#include <cstdio>

#include "lie_interpolation.h"

namespace omnimapper::core {

namespace {

// Left Jacobian of SO(3), V in t = V(phi) rho (micro Lie theory eq. 145 with
// Jl(phi) = Jr(-phi)).
Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& phi) { return rightJacobianSO3(-phi); }

}  // namespace

// SE(3) exponential in (rho, phi) order: R = Exp(phi), t = Jl(phi) rho
// (micro Lie theory, eq. 172).
Pose3 Pose3::Exp(const Tangent& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return Pose3(expQuaternion(phi), leftJacobianSO3(phi) * rho);
}

Pose3::Tangent Pose3::Log() const {
  Tangent xi;
  const Eigen::Vector3d phi = logQuaternion(q_);
  xi.tail<3>() = phi;
  // Jl^-1(phi) = Jr^-1(-phi).
  xi.head<3>() = rightJacobianInverseSO3(-phi) * t_;
  return xi;
}

Pose3::Jacobian Pose3::Adjoint() const {
  const Eigen::Matrix3d r = rotationMatrix();
  Jacobian ad = Jacobian::Zero();
  ad.topLeftCorner<3, 3>() = r;
  ad.topRightCorner<3, 3>() = hat(t_) * r;
  ad.bottomRightCorner<3, 3>() = r;
  return ad;
}

std::string Pose3::toString() const {
  char buf[192];
  std::snprintf(buf, sizeof(buf), "Pose3(t=[%.6g, %.6g, %.6g], q=[w=%.6g, %.6g, %.6g, %.6g])",
                t_.x(), t_.y(), t_.z(), q_.w(), q_.x(), q_.y(), q_.z());
  return buf;
}

Pose3 interpolate(const Pose3& a, const Pose3& b, double alpha) {
  return detail::geodesicInterpolate(a, b, alpha);
}

Pose3 interpolate(Timestamp t0, const Pose3& a, Timestamp t1, const Pose3& b, Timestamp t) {
  return interpolate(a, b, detail::timeFraction(t0, t1, t));
}

}  // namespace omnimapper::core
