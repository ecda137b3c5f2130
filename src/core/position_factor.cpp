#include "omnimapper/core/graph/position_factor.h"

#include <cstdlib>

#include <spdlog/spdlog.h>

namespace omnimapper::core {

namespace {

using RowMat36 = Eigen::Matrix<double, 3, 6, Eigen::RowMajor>;
using RowMat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
}  // namespace

PositionFactor3::PositionFactor3(Key pose, const Eigen::Vector3d& z_world,
                                 const Eigen::Vector3d& lever_base, NoiseModel noise,
                                 RobustKernel kernel)
    : Factor({pose}, {VariableType::pose3()}, std::move(noise), kernel), z_(z_world), lever_(lever_base) {
  checkResidualDim("PositionFactor3", residualDim() == 3, residualDim(), 3);
}

// e = t + R l - z. Under (R Exp(phi), t + R rho): de/drho = R and
// R Exp(phi) l ~= R l - R [l]x phi, so de/dphi = -R [l]x.
bool PositionFactor3::evaluateError(const double* const* x, double* error,
                                    double* const* jacobians) const {
  const Pose3 T = Pose3::fromArray(x[0]);
  const Eigen::Matrix3d R = T.rotationMatrix();
  Eigen::Map<Eigen::Vector3d>{error} = T.translation() + R * lever_ - z_;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<RowMat36> J(jacobians[0]);
    J.leftCols<3>() = R;
    J.rightCols<3>() = -R * hat(lever_);
  }
  return true;
}

PositionFactor2::PositionFactor2(Key pose, const Eigen::Vector2d& z_world,
                                 const Eigen::Vector2d& lever_base, NoiseModel noise,
                                 RobustKernel kernel)
    : Factor({pose}, {VariableType::pose2()}, std::move(noise), kernel), z_(z_world), lever_(lever_base) {
  checkResidualDim("PositionFactor2", residualDim() == 2, residualDim(), 2);
}

// e = t + R l - z; de/drho = R, de/dtheta = R J l with J the 90-degree rotation.
bool PositionFactor2::evaluateError(const double* const* x, double* error,
                                    double* const* jacobians) const {
  const Pose2 T = Pose2::fromArray(x[0]);
  const Eigen::Matrix2d R = T.rotationMatrix();
  Eigen::Map<Eigen::Vector2d>{error} = T.translation() + R * lever_ - z_;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<RowMat23> J(jacobians[0]);
    J.leftCols<2>() = R;
    J.col(2) = R * Eigen::Vector2d(-lever_.y(), lever_.x());
  }
  return true;
}

}  // namespace omnimapper::core
