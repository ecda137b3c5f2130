#include "omnimapper/core/graph/range_bearing_factor.h"

#include <cmath>

#include "pose_factor_math.h"

namespace omnimapper::core {

RangeBearingFactor2::RangeBearingFactor2(Key pose, Key point, double bearing, double range,
                                         NoiseModel noise, const Pose2& T_base_sensor,
                                         RobustKernel kernel)
    : Factor({pose, point}, {VariableType::pose2(), VariableType::point2()}, std::move(noise),
             kernel),
      bearing_(bearing),
      range_(range),
      T_base_sensor_(T_base_sensor) {
  checkResidualDim("RangeBearingFactor2", residualDim() == 2, residualDim(), 2);
}

// p = landmark in the sensor frame, with dp/dx and dp/dl as for PosePointFactor2
// (detail::SensorPoint); d atan2(py, px)/dp = (-py, px)/r^2 and d|p|/dp = p^T / r.
bool RangeBearingFactor2::evaluateError(const double* const* x, double* error,
                                        double* const* jacobians) const {
  const detail::SensorPoint<Pose2> s(Pose2::fromArray(x[0]), T_base_sensor_,
                                     Eigen::Map<const Eigen::Vector2d>(x[1]));
  const Eigen::Vector2d& p = s.p;
  const double r2 = p.squaredNorm();
  if (!(r2 > 1e-18)) return false;  // bearing undefined at the sensor origin
  const double r = std::sqrt(r2);
  error[0] = wrapAngle(std::atan2(p.y(), p.x()) - bearing_);
  error[1] = r - range_;
  if (jacobians == nullptr) return true;
  Eigen::Matrix2d dh_dp;
  dh_dp << -p.y() / r2, p.x() / r2, p.x() / r, p.y() / r;
  if (jacobians[0] != nullptr) {
    Eigen::Map<detail::RowMat<2, 3>>{jacobians[0]} = dh_dp * s.poseJacobian();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<detail::RowMat<2, 2>>{jacobians[1]} = dh_dp * s.pointJacobian();
  }
  return true;
}

}  // namespace omnimapper::core
