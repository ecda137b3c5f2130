// Timestamp association of a ground-truth and an estimated trajectory.
//
// Each estimated pose is paired with at most one ground-truth pose and the
// other way round (one-to-one). Candidate pairs are those with
// |t_gt - (t_est + offset)| <= max_diff; they are accepted greedily in order
// of increasing time difference (ties: lower gt index, then lower est index),
// as TUM's associate.py does. Where every pose's nearest partner is unique
// this is exactly evo's rule (nearest stamp within max_diff, default 0.01 s).
// The pairs come out in increasing ground-truth time.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/data/trajectory.h"

namespace omnimapper::eval {

struct AssociationOptions {
  double max_diff_s = 0.01;  ///< largest accepted |t_gt - t_est - offset|, seconds, >= 0
  double offset_s = 0.0;     ///< added to every estimated stamp before matching, seconds
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

struct AssociatedPair {
  std::size_t gt;   ///< index into the ground truth
  std::size_t est;  ///< index into the estimate
};

std::vector<AssociatedPair> associate(const core::Trajectory& gt, const core::Trajectory& est,
                                      const AssociationOptions& options = AssociationOptions());

/// Associated poses side by side: gt[i] and est[i] belong to stamps[i] (the
/// ground-truth stamp). The metrics work on this.
struct MatchedPoses {
  std::vector<core::Timestamp> stamps;
  std::vector<core::Pose3> gt;
  std::vector<core::Pose3> est;
  std::size_t size() const { return stamps.size(); }
};

MatchedPoses matchPoses(const core::Trajectory& gt, const core::Trajectory& est,
                        const std::vector<AssociatedPair>& pairs);

}  // namespace omnimapper::eval
