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

}  // namespace

int VariableType::ambientDim() const {
  switch (kind) {
    case VariableKind::kPose2: return 3;
    case VariableKind::kPose3: return 7;
    case VariableKind::kPoint2: return 2;
    case VariableKind::kPoint3: return 3;
    case VariableKind::kVector: return vector_dim;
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

bool Variable::isValid() const {
  if (value_.size() != type_.ambientDim() || value_.size() == 0) return false;
  if (!value_.allFinite()) return false;
  if (type_.kind == VariableKind::kPose3) {
    const double n = value_.tail<4>().norm();
    if (std::abs(n - 1.0) > 1e-6) return false;
  }
  if (type_.kind == VariableKind::kVector && (type_.vector_dim < 1 || type_.vector_dim > kMaxVariableDim))
    return false;
  return true;
}

}  // namespace omnimapper::core
