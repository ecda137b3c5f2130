// Private to src/core: the geodesic interpolation shared by Pose2 and Pose3,
// a * Exp(alpha * Log(a^-1 b)) -- constant body-frame velocity between the
// two poses (Sola et al., "A micro Lie theory", arXiv:1812.01537, eq. 13
// applied to the right-plus). The end points are returned exactly.
#pragma once

#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core::detail {

template <class PoseT>
PoseT geodesicInterpolate(const PoseT& a, const PoseT& b, double alpha) {
  if (alpha == 0.0) return a;
  if (alpha == 1.0) return b;
  return a * PoseT::Exp(alpha * a.between(b).Log());
}

/// (t - t0) / (t1 - t0) in exact integer nanoseconds.
inline double timeFraction(Timestamp t0, Timestamp t1, Timestamp t) {
  return static_cast<double>(nanosecondsBetween(t0, t)) /
         static_cast<double>(nanosecondsBetween(t0, t1));
}

}  // namespace omnimapper::core::detail
