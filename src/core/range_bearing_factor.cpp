#include "omnimapper/core/graph/range_bearing_factor.h"

#include <cmath>

#include <cstdlib>

#include <spdlog/spdlog.h>

namespace omnimapper::core {

namespace {

using RowMat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
using RowMat22 = Eigen::Matrix<double, 2, 2, Eigen::RowMajor>;
}  // namespace

RangeBearingFactor2::RangeBearingFactor2(Key pose, Key point, double bearing, double range,
                                         NoiseModel noise, const Pose2& T_base_sensor,
                                         RobustKernel kernel)
    : Factor({pose, point}, {VariableType::pose2(), VariableType::point2()}, std::move(noise), kernel),
      bearing_(bearing),
      range_(range),
      T_base_sensor_(T_base_sensor) {
  checkResidualDim("RangeBearingFactor2", residualDim() == 2, residualDim(), 2);
}

// p = landmark in the sensor frame (see PosePointFactor2 for dp/dx);
// d atan2(py, px)/dp = (-py, px)/r^2 and d|p|/dp = p^T / r.
bool RangeBearingFactor2::evaluateError(const double* const* x, double* error,
                                        double* const* jacobians) const {
  const Pose2 T = Pose2::fromArray(x[0]);
  const Eigen::Map<const Eigen::Vector2d> l(x[1]);
  const Eigen::Vector2d p_b = T.transformTo(l);
  const Eigen::Vector2d p = T_base_sensor_.transformTo(p_b);
  const double r2 = p.squaredNorm();
  if (!(r2 > 1e-18)) return false;  // bearing undefined at the sensor origin
  const double r = std::sqrt(r2);
  error[0] = wrapAngle(std::atan2(p.y(), p.x()) - bearing_);
  error[1] = r - range_;
  if (jacobians == nullptr) return true;
  Eigen::Matrix2d dh_dp;
  dh_dp << -p.y() / r2, p.x() / r2, p.x() / r, p.y() / r;
  const Eigen::Matrix2d rs_t = T_base_sensor_.rotationMatrix().transpose();
  if (jacobians[0] != nullptr) {
    Eigen::Matrix<double, 2, 3> dp_dx;
    dp_dx.leftCols<2>() = -rs_t;
    dp_dx.col(2) = rs_t * Eigen::Vector2d(p_b.y(), -p_b.x());
    Eigen::Map<RowMat23>{jacobians[0]} = dh_dp * dp_dx;
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat22>{jacobians[1]} = dh_dp * rs_t * T.rotationMatrix().transpose();
  }
  return true;
}

}  // namespace omnimapper::core
