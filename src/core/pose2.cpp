#include "omnimapper/core/math/pose2.h"

#include <cstdio>

namespace omnimapper::core {

// SE(2) exponential: t = V(omega) v with V = [a -b; b a], a = sin(w)/w,
// b = (1 - cos(w))/w (Sola et al., "A micro Lie theory", arXiv:1812.01537,
// eq. 156). The Taylor branch keeps full precision near zero.
Pose2 Pose2::Exp(const Tangent& xi) {
  const double w = xi.z();
  double a, b;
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
  return Pose2(a * xi.x() - b * xi.y(), b * xi.x() + a * xi.y(), w);
}

Pose2::Tangent Pose2::Log() const {
  const double w = theta_;
  double a, b;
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
  // Inverse of V = [a -b; b a] is [a b; -b a] / (a^2 + b^2).
  const double det = a * a + b * b;
  Tangent xi;
  xi.x() = (a * t_.x() + b * t_.y()) / det;
  xi.y() = (-b * t_.x() + a * t_.y()) / det;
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
  if (alpha == 0.0) return a;
  if (alpha == 1.0) return b;
  return a * Pose2::Exp(alpha * a.between(b).Log());
}

Pose2 interpolate(Timestamp t0, const Pose2& a, Timestamp t1, const Pose2& b, Timestamp t) {
  const double alpha = static_cast<double>(nanosecondsBetween(t0, t)) /
                       static_cast<double>(nanosecondsBetween(t0, t1));
  return interpolate(a, b, alpha);
}

}  // namespace omnimapper::core
