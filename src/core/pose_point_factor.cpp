#include "omnimapper/core/graph/pose_point_factor.h"

#include <cstdlib>

#include <spdlog/spdlog.h>

namespace omnimapper::core {

namespace {

using RowMat36 = Eigen::Matrix<double, 3, 6, Eigen::RowMajor>;
using RowMat33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
using RowMat22 = Eigen::Matrix<double, 2, 2, Eigen::RowMajor>;
}  // namespace

PosePointFactor2::PosePointFactor2(Key pose, Key point, const Eigen::Vector2d& z_sensor,
                                   NoiseModel noise, const Pose2& T_base_sensor, RobustKernel kernel)
    : Factor({pose, point}, {VariableType::pose2(), VariableType::point2()}, std::move(noise), kernel),
      z_(z_sensor),
      T_base_sensor_(T_base_sensor) {
  checkResidualDim("PosePointFactor2", residualDim() == 2, residualDim(), 2);
}

// p_b = R^T (l - t), p_s = R_s^T (p_b - t_s), e = p_s - z. Under the pose increment:
// dp_b/drho = -I, dp_b/dtheta = -J p_b (R(-dtheta) p_b ~= p_b - dtheta J p_b); dp_b/dl = R^T.
bool PosePointFactor2::evaluateError(const double* const* x, double* error,
                                     double* const* jacobians) const {
  const Pose2 T = Pose2::fromArray(x[0]);
  const Eigen::Map<const Eigen::Vector2d> l(x[1]);
  const Eigen::Vector2d p_b = T.transformTo(l);
  Eigen::Map<Eigen::Vector2d>{error} = T_base_sensor_.transformTo(p_b) - z_;
  if (jacobians == nullptr) return true;
  const Eigen::Matrix2d rs_t = T_base_sensor_.rotationMatrix().transpose();
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMat23> J(jacobians[0]);
    J.leftCols<2>() = -rs_t;
    J.col(2) = rs_t * Eigen::Vector2d(p_b.y(), -p_b.x());
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat22>{jacobians[1]} = rs_t * T.rotationMatrix().transpose();
  }
  return true;
}

PosePointFactor3::PosePointFactor3(Key pose, Key point, const Eigen::Vector3d& z_sensor,
                                   NoiseModel noise, const Pose3& T_base_sensor, RobustKernel kernel)
    : Factor({pose, point}, {VariableType::pose3(), VariableType::point3()}, std::move(noise), kernel),
      z_(z_sensor),
      T_base_sensor_(T_base_sensor) {
  checkResidualDim("PosePointFactor3", residualDim() == 3, residualDim(), 3);
}

// p_b = R^T (l - t): dp_b/drho = -I, dp_b/dphi = [p_b]x (Exp(-phi) p_b ~= p_b + [p_b]x phi),
// dp_b/dl = R^T; then p_s = R_s^T (p_b - t_s).
bool PosePointFactor3::evaluateError(const double* const* x, double* error,
                                     double* const* jacobians) const {
  const Pose3 T = Pose3::fromArray(x[0]);
  const Eigen::Map<const Eigen::Vector3d> l(x[1]);
  const Eigen::Vector3d p_b = T.transformTo(l);
  Eigen::Map<Eigen::Vector3d>{error} = T_base_sensor_.transformTo(p_b) - z_;
  if (jacobians == nullptr) return true;
  const Eigen::Matrix3d rs_t = T_base_sensor_.rotationMatrix().transpose();
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMat36> J(jacobians[0]);
    J.leftCols<3>() = -rs_t;
    J.rightCols<3>() = rs_t * hat(p_b);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat33>{jacobians[1]} = rs_t * T.rotationMatrix().transpose();
  }
  return true;
}

}  // namespace omnimapper::core
