#include "omnimapper/core/graph/position_factor.h"

#include "pose_factor_math.h"

namespace omnimapper::core {

using detail::PoseKind;

template <typename PoseT>
PositionFactor<PoseT>::PositionFactor(Key pose, const Point& z_world, const Point& lever_base,
                                      NoiseModel noise, RobustKernel kernel)
    : Factor({pose}, {PoseKind<PoseT>::pose()}, std::move(noise), kernel),
      z_(z_world),
      lever_(lever_base) {
  checkResidualDim(detail::factorName<PoseT>("PositionFactor").c_str(),
                   residualDim() == PoseT::kPointDim, residualDim(), PoseT::kPointDim);
}

template <typename PoseT>
std::string PositionFactor<PoseT>::typeName() const {
  return detail::factorName<PoseT>("Position");
}

// e = t + R l - z. Under (R Exp(w), t + R rho): de/drho = R and
// R Exp(w) l ~= R l + R rotationDerivative(l) w, so
//   3D: de/dphi = -R [l]x;
//   2D: de/dtheta = R J l with J the 90-degree rotation.
template <typename PoseT>
bool PositionFactor<PoseT>::evaluateError(const double* const* x, double* error,
                                          double* const* jacobians) const {
  constexpr int kD = PoseT::kPointDim;
  const PoseT T = PoseT::fromArray(x[0]);
  const Eigen::Matrix<double, kD, kD> R = T.rotationMatrix();
  Eigen::Map<Point>{error} = T.translation() + R * lever_ - z_;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<detail::RowMat<kD, PoseT::kTangentDim>> J(jacobians[0]);
    J.template leftCols<kD>() = R;
    J.template rightCols<detail::kRotationDim<PoseT>>() =
        R * PoseKind<PoseT>::rotationDerivative(lever_);
  }
  return true;
}

template class PositionFactor<Pose2>;
template class PositionFactor<Pose3>;

}  // namespace omnimapper::core
