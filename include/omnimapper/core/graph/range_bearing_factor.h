// RangeBearingFactor2: a 2D landmark seen at (bearing, range) from a Pose2,
//   p = T_base_sensor^-1 * (T_world_base^-1 * l),
//   e = (wrap(atan2(p.y, p.x) - bearing), |p| - range)   (radians, metres).
// Evaluation fails (returns false) when the landmark is at the sensor origin.
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

class RangeBearingFactor2 : public Factor {
 public:
  RangeBearingFactor2(Key pose, Key point, double bearing, double range, NoiseModel noise,
                      const Pose2& T_base_sensor = Pose2(), RobustKernel kernel = RobustKernel());
  std::string typeName() const override { return "RangeBearing2"; }
  double bearing() const { return bearing_; }
  double range() const { return range_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  double bearing_;
  double range_;
  Pose2 T_base_sensor_;
};

}  // namespace omnimapper::core
