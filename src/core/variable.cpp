#include "omnimapper/core/graph/variable.h"

#include "omnimapper/core/base/check.h"

#include <cassert>
#include <cmath>


namespace omnimapper::core {

namespace {

[[noreturn]] void typeMismatch(const VariableType& have, const char* want) {
  detail::checkFailed(__FILE__, __LINE__, "type matches",
                      fmt::format("Variable holds {} but was read as {}", have.name(), want));
}

// ---- Plane3: S^2 x R (docs/plane_frames.md) --------------------------------
//
// The normal lives on the unit sphere. Its retraction is the exponential map
// of S^2, n (+) v = cos|v| n + sin|v| v/|v| for v = B(n) delta in the tangent
// plane at n (Absil, Mahony, Sepulchre, "Optimization Algorithms on Matrix
// Manifolds", 2008, ex. 5.4.1); the inverse (log map) is
// Log_n0(n) = theta w/|w| with w = n - (n0.n) n0, theta = atan2(|w|, n0.n).
// This is GTSAM's Unit3 construction with an explicit basis; d is additive.

Eigen::Vector3d sphereExp(const Eigen::Vector3d& n, const Eigen::Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-12) return (n + v).normalized();
  return (std::cos(a) * n + (std::sin(a) / a) * v).normalized();
}

// Log_n0(n) as a tangent 3-vector (n0 and n unit). Undefined at n = -n0; we
// return a vector of length pi along b1 there, which keeps the output finite.
Eigen::Vector3d sphereLog(const Eigen::Vector3d& n0, const Eigen::Vector3d& n) {
  const double c = n0.dot(n);
  const Eigen::Vector3d w = n - c * n0;
  const double s = w.norm();
  if (s < 1e-12) {
    if (c > 0) return w;  // n == n0 up to rounding: first order, Log = w
    return M_PI * planeTangentBasis(n0).col(0);
  }
  return (std::atan2(s, c) / s) * w;
}

// d Log_n0(n) / dn (3x3) for unit n0, n. With c = n0.n, w = n - c n0,
// s = |w|, u = w/s, theta = atan2(s, c):
//   dv = (theta/s) P dn + u (d theta - (theta/s) ds),  P = I - n0 n0^T,
//   ds = u^T dn,  d theta = c ds - s dc = (c u^T - s n0^T) dn  (s^2 + c^2 = 1),
// so dv/dn = (theta/s) P + u ((c - theta/s) u^T - s n0^T). As s -> 0 with
// c > 0, theta/s -> 1 and the second term vanishes: dv/dn -> P.
Eigen::Matrix3d sphereLogJacobian(const Eigen::Vector3d& n0, const Eigen::Vector3d& n) {
  const double c = n0.dot(n);
  const Eigen::Vector3d w = n - c * n0;
  const double s = w.norm();
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n0 * n0.transpose();
  if (s < 1e-9) return P;
  const Eigen::Vector3d u = w / s;
  const double k = std::atan2(s, c) / s;
  return k * P + u * ((c - k) * u.transpose() - s * n0.transpose());
}

}  // namespace

Eigen::Matrix<double, 3, 2> planeTangentBasis(const Eigen::Vector3d& n) {
  // The axis of the smallest |n_i| is farthest from n, so e x n is well
  // conditioned (|e x n| >= sqrt(2/3)).
  int axis = 0;
  if (std::abs(n.y()) < std::abs(n[axis])) axis = 1;
  if (std::abs(n.z()) < std::abs(n[axis])) axis = 2;
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = e.cross(n).normalized();
  B.col(1) = n.cross(B.col(0)).normalized();
  return B;
}

int VariableType::ambientDim() const {
  switch (kind) {
    case VariableKind::kPose2: return 3;
    case VariableKind::kPose3: return 7;
    case VariableKind::kPoint2: return 2;
    case VariableKind::kPoint3: return 3;
    case VariableKind::kVector: return vector_dim;
    case VariableKind::kPlane3: return 4;
  }
  return 0;
}

int VariableType::tangentDim() const {
  switch (kind) {
    case VariableKind::kPose2: return 3;
    case VariableKind::kPose3: return 6;
    case VariableKind::kPoint2: return 2;
    case VariableKind::kPoint3: return 3;
    case VariableKind::kVector: return vector_dim;
    case VariableKind::kPlane3: return 3;
  }
  return 0;
}

std::string VariableType::name() const {
  switch (kind) {
    case VariableKind::kPose2: return "Pose2";
    case VariableKind::kPose3: return "Pose3";
    case VariableKind::kPoint2: return "Point2";
    case VariableKind::kPoint3: return "Point3";
    case VariableKind::kVector: return "Vector" + std::to_string(vector_dim);
    case VariableKind::kPlane3: return "Plane3";
  }
  return "?";
}

void retract(const VariableType& type, const double* x, const double* delta, double* out) {
  switch (type.kind) {
    case VariableKind::kPose2:
      Pose2::fromArray(x).retract(Eigen::Map<const Eigen::Vector3d>(delta)).toArray(out);
      return;
    case VariableKind::kPose3:
      Pose3::fromArray(x).retract(Eigen::Map<const Vector6d>(delta)).toArray(out);
      return;
    case VariableKind::kPlane3: {
      const Eigen::Vector3d n = Eigen::Map<const Eigen::Vector3d>(x);
      const double d = x[3] + delta[2];
      const Eigen::Vector3d v = planeTangentBasis(n) * Eigen::Vector2d(delta[0], delta[1]);
      Eigen::Map<Eigen::Vector3d>{out} = sphereExp(n, v);
      out[3] = d;
      return;
    }
    default:
      for (int i = 0; i < type.ambientDim(); ++i) out[i] = x[i] + delta[i];
      return;
  }
}

void localCoordinates(const VariableType& type, const double* x0, const double* x, double* delta) {
  switch (type.kind) {
    case VariableKind::kPose2:
      Eigen::Map<Eigen::Vector3d>{delta} = Pose2::fromArray(x0).localCoordinates(Pose2::fromArray(x));
      return;
    case VariableKind::kPose3:
      Eigen::Map<Vector6d>{delta} = Pose3::fromArray(x0).localCoordinates(Pose3::fromArray(x));
      return;
    case VariableKind::kPlane3: {
      const Eigen::Vector3d n0 = Eigen::Map<const Eigen::Vector3d>(x0);
      const Eigen::Vector3d n = Eigen::Map<const Eigen::Vector3d>(x);
      const Eigen::Vector2d t = planeTangentBasis(n0).transpose() * sphereLog(n0, n);
      delta[0] = t.x();
      delta[1] = t.y();
      delta[2] = x[3] - x0[3];
      return;
    }
    default:
      for (int i = 0; i < type.ambientDim(); ++i) delta[i] = x[i] - x0[i];
      return;
  }
}

// d/d eps localCoordinates(x0, x (+) eps). With x (+) eps = (R Exp(eps_phi),
// t + R eps_rho): the translation part R0^T (t + R eps_rho - t0) has Jacobian
// R0^T R; the rotation part Log(R0^T R Exp(eps_phi)) has Jr^-1(phi)
// (micro Lie theory eq. 144 and the right-plus chain rule).
void localCoordinatesJacobian(const VariableType& type, const double* x0, const double* x,
                              double* jacobian) {
  const int n = type.tangentDim();
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobian, n, n);
  switch (type.kind) {
    case VariableKind::kPose2: {
      const Pose2 a = Pose2::fromArray(x0), b = Pose2::fromArray(x);
      J.setZero();
      J.topLeftCorner(2, 2) = a.rotationMatrix().transpose() * b.rotationMatrix();
      J(2, 2) = 1.0;
      return;
    }
    case VariableKind::kPose3: {
      const Pose3 a = Pose3::fromArray(x0), b = Pose3::fromArray(x);
      const Eigen::Quaterniond dq = a.rotation().conjugate() * b.rotation();
      J.setZero();
      J.topLeftCorner(3, 3) = dq.toRotationMatrix();
      J.bottomRightCorner(3, 3) = rightJacobianInverseSO3(logQuaternion(dq));
      return;
    }
    case VariableKind::kPlane3: {
      // Chain rule: x (+) eps moves n by B(n) eps[0..1] to first order, then
      // B(n0)^T Log_n0 (see sphereLogJacobian).
      const Eigen::Vector3d n0 = Eigen::Map<const Eigen::Vector3d>(x0);
      const Eigen::Vector3d n = Eigen::Map<const Eigen::Vector3d>(x);
      J.setZero();
      J.topLeftCorner(2, 2) =
          planeTangentBasis(n0).transpose() * sphereLogJacobian(n0, n) * planeTangentBasis(n);
      J(2, 2) = 1.0;
      return;
    }
    default:
      J.setIdentity();
      return;
  }
}

Variable::Variable(VariableType type, Eigen::VectorXd value)
    : type_(type), value_(std::move(value)) {
  assert(value_.size() == type_.ambientDim());
}

Variable Variable::fromPose2(const Pose2& p) {
  Eigen::VectorXd v(3);
  p.toArray(v.data());
  return Variable(VariableType::pose2(), std::move(v));
}

Variable Variable::fromPose3(const Pose3& p) {
  Eigen::VectorXd v(7);
  p.toArray(v.data());
  return Variable(VariableType::pose3(), std::move(v));
}

Variable Variable::fromPoint2(const Eigen::Vector2d& p) { return Variable(VariableType::point2(), p); }
Variable Variable::fromPoint3(const Eigen::Vector3d& p) { return Variable(VariableType::point3(), p); }
Variable Variable::fromVector(const Eigen::VectorXd& v) {
  return Variable(VariableType::vector(static_cast<int>(v.size())), v);
}

Variable Variable::fromPlane3(const Eigen::Vector3d& n, double d) {
  const double norm = n.norm();
  OMNIMAPPER_CHECK(norm > 0.0 && std::isfinite(norm), "Plane3 normal must be non-zero");
  Eigen::VectorXd v(4);
  v << n / norm, d / norm;
  return Variable(VariableType::plane3(), std::move(v));
}

Pose2 Variable::pose2() const {
  if (type_.kind != VariableKind::kPose2) typeMismatch(type_, "Pose2");
  return Pose2::fromArray(value_.data());
}
Pose3 Variable::pose3() const {
  if (type_.kind != VariableKind::kPose3) typeMismatch(type_, "Pose3");
  return Pose3::fromArray(value_.data());
}
Eigen::Vector2d Variable::point2() const {
  if (type_.kind != VariableKind::kPoint2) typeMismatch(type_, "Point2");
  return value_.head<2>();
}
Eigen::Vector3d Variable::point3() const {
  if (type_.kind != VariableKind::kPoint3) typeMismatch(type_, "Point3");
  return value_.head<3>();
}
Eigen::Vector4d Variable::plane3() const {
  if (type_.kind != VariableKind::kPlane3) typeMismatch(type_, "Plane3");
  return value_.head<4>();
}

bool Variable::isValid() const {
  if (value_.size() != type_.ambientDim() || value_.size() == 0) return false;
  if (!value_.allFinite()) return false;
  if (type_.kind == VariableKind::kPose3) {
    const double n = value_.tail<4>().norm();
    if (std::abs(n - 1.0) > 1e-6) return false;
  }
  if (type_.kind == VariableKind::kPlane3 && std::abs(value_.head<3>().norm() - 1.0) > 1e-6)
    return false;
  if (type_.kind == VariableKind::kVector && (type_.vector_dim < 1 || type_.vector_dim > kMaxVariableDim))
    return false;
  return true;
}

}  // namespace omnimapper::core
