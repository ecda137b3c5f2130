// APE: the absolute pose error of associated (and usually aligned) poses.
//
// Per pose: the translation error |t_est - t_gt| in metres (evo's "translation
// part") and the rotation error, the angle of R_est^T R_gt in degrees (evo's
// "rotation angle" in degrees).
#pragma once

#include <vector>

#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/eval/association.h"
#include "omnimapper/eval/statistics.h"

namespace omnimapper::eval {

struct ApeResult {
  ErrorStats translation;   ///< metres
  ErrorStats rotation_deg;  ///< degrees
  std::vector<core::Timestamp> stamps;
  std::vector<double> translation_errors;
  std::vector<double> rotation_errors_deg;
};

/// `poses.est` is taken as it is (apply the alignment first).
ApeResult computeApe(const MatchedPoses& poses);

}  // namespace omnimapper::eval
