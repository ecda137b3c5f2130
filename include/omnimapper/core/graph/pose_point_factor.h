// Pose-to-point landmark factors: a landmark point l (world frame) observed
// as z in the sensor frame of a pose,
//   e = T_base_sensor^-1 * (T_world_base^-1 * l) - z,
// with T_base_sensor a fixed extrinsic (identity by default). Metres.
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

/// The pose-to-point factor of a pose type, PoseT = Pose2 (with a Point2
/// landmark) or Pose3 (Point3); the only two instantiations are compiled in
/// pose_point_factor.cpp; use the names below. Residual size PoseT::kPointDim.
template <typename PoseT>
class PosePointFactor : public Factor {
 public:
  using Point = typename PoseT::Point;

  PosePointFactor(Key pose, Key point, const Point& z_sensor, NoiseModel noise,
                  const PoseT& T_base_sensor = PoseT(), RobustKernel kernel = RobustKernel());
  std::string typeName() const override;  ///< "PosePoint2" / "PosePoint3"
  const Point& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  Point z_;
  PoseT T_base_sensor_;
};

extern template class PosePointFactor<Pose2>;
extern template class PosePointFactor<Pose3>;
using PosePointFactor2 = PosePointFactor<Pose2>;
using PosePointFactor3 = PosePointFactor<Pose3>;

}  // namespace omnimapper::core
