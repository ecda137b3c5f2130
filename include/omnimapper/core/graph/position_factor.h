// PositionFactor: an absolute position measurement of a point rigidly
// attached to a pose (a GPS antenna with lever arm), in the world frame.
//
//   3D: e = t + R * lever - z   (pose is T_world_base, lever in the base frame, metres)
//   2D: e = t + R * lever - z   (Pose2 and a 2D lever arm)
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

/// The position factor of a pose type, PoseT = Pose2 (2D lever arm and fix)
/// or Pose3 (the only two instantiations, compiled in position_factor.cpp);
/// use the names below. Residual size PoseT::kPointDim (metres).
template <typename PoseT>
class PositionFactor : public Factor {
 public:
  using Point = typename PoseT::Point;

  /// `z_world`: the measured position (world frame); `lever_base`: the
  /// antenna in the base frame of the pose.
  PositionFactor(Key pose, const Point& z_world, const Point& lever_base, NoiseModel noise,
                 RobustKernel kernel = RobustKernel());
  std::string typeName() const override;  ///< "Position2" / "Position3"
  const Point& measurement() const { return z_; }
  const Point& leverArm() const { return lever_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  Point z_;
  Point lever_;
};

extern template class PositionFactor<Pose2>;
extern template class PositionFactor<Pose3>;
using PositionFactor2 = PositionFactor<Pose2>;
using PositionFactor3 = PositionFactor<Pose3>;

}  // namespace omnimapper::core
