#include "omnimapper/core/math/pose2.h"

#include <cstdio>

#include "lie_interpolation.h"

namespace omnimapper::core {

namespace {

// The entries of SE(2)'s left Jacobian V(w) = [a -b; b a], a = sin(w)/w,
// b = (1 - cos(w))/w (Sola et al., "A micro Lie theory", arXiv:1812.01537,
// eq. 156), shared by Exp (t = V v) and Log (v = V^-1 t). The Taylor branch
// keeps full precision near zero.
struct SE2LeftJacobian {
  double a, b;
  explicit SE2LeftJacobian(double w) {
    if (std::abs(w) < 1e-9) {
      a = 1.0 - w * w / 6.0;
      b = 0.5 * w;
    } else {
      a = std::sin(w) / w;
      // 1 - cos(w) = 2 sin^2(w/2) without the cancellation that loses all
      // digits of b for |w| <~ 1e-8 (and half of them at 1e-4).
      const double s = std::sin(0.5 * w);
      b = 2.0 * s * s / w;
    }
  }
};

}  // namespace

Pose2 Pose2::Exp(const Tangent& xi) {
  const double w = xi.z();
  const SE2LeftJacobian v(w);
  return Pose2(v.a * xi.x() - v.b * xi.y(), v.b * xi.x() + v.a * xi.y(), w);
}

Pose2::Tangent Pose2::Log() const {
  const double w = theta_;
  const SE2LeftJacobian v(w);
  // Inverse of V = [a -b; b a] is [a b; -b a] / (a^2 + b^2).
  const double det = v.a * v.a + v.b * v.b;
  Tangent xi;
  xi.x() = (v.a * t_.x() + v.b * t_.y()) / det;
  xi.y() = (-v.b * t_.x() + v.a * t_.y()) / det;
  xi.z() = w;
  return xi;
}

Pose2::Jacobian Pose2::Adjoint() const {
  Jacobian ad = Jacobian::Identity();
  ad.topLeftCorner<2, 2>() = rotationMatrix();
  ad(0, 2) = t_.y();
  ad(1, 2) = -t_.x();
  return ad;
}

std::string Pose2::toString() const {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "Pose2(x=%.6g, y=%.6g, theta=%.6g)", t_.x(), t_.y(), theta_);
  return buf;
}

Pose2 interpolate(const Pose2& a, const Pose2& b, double alpha) {
  return detail::geodesicInterpolate(a, b, alpha);
}

Pose2 interpolate(Timestamp t0, const Pose2& a, Timestamp t1, const Pose2& b, Timestamp t) {
  return interpolate(a, b, detail::timeFraction(t0, t1, t));
}

}  // namespace omnimapper::core
