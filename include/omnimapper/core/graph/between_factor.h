// Between factors: a relative measurement z = T_i^-1 T_j between two poses
// (odometry, scan matching, loop closures), or z = x_j - x_i between vectors.
//
// Errors follow g2o exactly, so chi2 values are comparable with g2o's:
//   Pose2: E = z^-1 T_i^-1 T_j,  e = (t_E, wrap(theta_E))                  (3)
//   Pose3: E = z^-1 T_i^-1 T_j,  e = (t_E, vec(q_E)) with q_E.w >= 0        (6)
// The Pose3 rotation error is the quaternion's vector part (sin of half the
// angle times the axis), as in g2o's EDGE_SE3:QUAT: its information block
// weighs that quantity, not the rotation angle.
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

/// The between factor of a pose type, PoseT = Pose2 or Pose3 (the only two
/// instantiations, compiled in between_factor.cpp); use the names below.
/// Residual size PoseT::kTangentDim; the noise model must match (aborts otherwise).
template <typename PoseT>
class BetweenPoseFactor : public Factor {
 public:
  /// z = T_i^-1 T_j, the pose of frame j in frame i.
  BetweenPoseFactor(Key i, Key j, const PoseT& z, NoiseModel noise,
                    RobustKernel kernel = RobustKernel());
  std::string typeName() const override;  ///< "BetweenPose2" / "BetweenPose3"
  const PoseT& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  PoseT z_;
  PoseT z_inv_;
};

extern template class BetweenPoseFactor<Pose2>;
extern template class BetweenPoseFactor<Pose3>;
using BetweenPose2Factor = BetweenPoseFactor<Pose2>;
using BetweenPose3Factor = BetweenPoseFactor<Pose3>;

/// e = x_j - x_i - z for two Vector/Point variables of the same type (for
/// example an IMU bias random walk).
class BetweenVectorFactor : public Factor {
 public:
  BetweenVectorFactor(Key i, Key j, VariableType type, Eigen::VectorXd z, NoiseModel noise,
                      RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "BetweenVector"; }
  const Eigen::VectorXd& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  Eigen::VectorXd z_;
};

}  // namespace omnimapper::core
