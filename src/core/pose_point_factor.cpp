#include "omnimapper/core/graph/pose_point_factor.h"

#include "pose_factor_math.h"

namespace omnimapper::core {

using detail::PoseKind;

template <typename PoseT>
PosePointFactor<PoseT>::PosePointFactor(Key pose, Key point, const Point& z_sensor,
                                        NoiseModel noise, const PoseT& T_base_sensor,
                                        RobustKernel kernel)
    : Factor({pose, point}, {PoseKind<PoseT>::pose(), PoseKind<PoseT>::point()}, std::move(noise),
             kernel),
      z_(z_sensor),
      T_base_sensor_(T_base_sensor) {
  checkResidualDim(detail::factorName<PoseT>("PosePointFactor").c_str(),
                   residualDim() == PoseT::kPointDim, residualDim(), PoseT::kPointDim);
}

template <typename PoseT>
std::string PosePointFactor<PoseT>::typeName() const {
  return detail::factorName<PoseT>("PosePoint");
}

// p_b = R^T (l - t), p_s = R_s^T (p_b - t_s), e = p_s - z. Under the pose increment
// dp_b/drho = -I and dp_b/drot is 2D: -J p_b (R(-dtheta) p_b ~= p_b - dtheta J p_b),
// 3D: [p_b]x (Exp(-phi) p_b ~= p_b + [p_b]x phi); dp_b/dl = R^T (detail::SensorPoint).
template <typename PoseT>
bool PosePointFactor<PoseT>::evaluateError(const double* const* x, double* error,
                                           double* const* jacobians) const {
  constexpr int kD = PoseT::kPointDim;
  const detail::SensorPoint<PoseT> s(PoseT::fromArray(x[0]), T_base_sensor_,
                                     Eigen::Map<const Point>(x[1]));
  Eigen::Map<Point>{error} = s.p - z_;
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<detail::RowMat<kD, PoseT::kTangentDim>>{jacobians[0]} = s.poseJacobian();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<detail::RowMat<kD, kD>>{jacobians[1]} = s.pointJacobian();
  }
  return true;
}

template class PosePointFactor<Pose2>;
template class PosePointFactor<Pose3>;

}  // namespace omnimapper::core
