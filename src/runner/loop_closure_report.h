// Loop-closure precision and recall of a run against its ground truth
// (private to omnimapper::runner; RunSummary::GroundTruthReport::loops).
//
// A loop factor (FactorMetadata::loop_closure, a BetweenPose3 or
// BetweenPose2 between two poses with stamps) is a true positive when its
// measured relative pose agrees with the ground-truth relative pose of the
// two stamps within kLoopMaxTranslation / kLoopMaxRotationDeg. Recall is over
// ground-truth revisits: a pose of the final trajectory is a revisit when the
// ground truth puts it within kRevisitRadius of a pose at least kRevisitGap
// older; consecutive revisit poses form one revisit, and a revisit is found
// when a true-positive loop ends (its newer pose) within it.
#pragma once

#include <cstddef>
#include <map>

#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/graph/high_level_graph.h"

namespace omnimapper::runner::detail {

inline constexpr double kLoopMaxTranslation = 0.5;  ///< m
inline constexpr double kLoopMaxRotationDeg = 2.0;  ///< deg
inline constexpr double kRevisitRadius = 5.0;       ///< m
inline constexpr double kRevisitGap = 30.0;         ///< s

struct LoopClosureCounts {
  std::size_t loops = 0;           ///< loop factors with a ground truth at both stamps
  std::size_t true_positives = 0;  ///< of `loops`, agreeing with it
  std::size_t revisits = 0;        ///< ground-truth revisits (runs of revisit poses)
  std::size_t revisits_found = 0;  ///< of `revisits`, ended in by a true positive
};

/// `reference`: the ground truth (any global frame: only relative poses and
/// distances are used); `trajectory`: the run's final poses (their stamps).
LoopClosureCounts evaluateLoopClosures(const core::HighLevelGraph& graph,
                                       const core::Trajectory& reference,
                                       const core::Trajectory& trajectory);

/// Poses of `trajectory` that no chain of measurement factors joins to its
/// first pose or to an absolute measurement (a factor on a single pose, such
/// as a GPS fix): the graph's edges without the Mapper's own "null_motion"
/// links (the weak identity that only keeps the chain connected) and
/// "anchor" priors. Nonzero when tracking was lost and never recovered by a
/// loop closure -- those poses float on null-motion guesses.
std::size_t countUnconnectedPoses(const core::HighLevelGraph& graph,
                                  const std::map<core::Timestamp, core::Key>& trajectory);

}  // namespace omnimapper::runner::detail
