// RPE: the relative pose error over a fixed delta (Sturm et al., IROS 2012),
// with evo's pair selection (evo/core/filters.py).
//
// For a pair (i, j): E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j), Q ground truth, P estimate;
// the translation error is |t(E)| in metres and the rotation error the angle of
// R(E) in degrees.
//
// Pairs are chosen on the estimate's poses (or the ground truth's with
// pairs_from_reference), as evo does:
//  * frames, consecutive: indices 0, d, 2d, ...; pairs of neighbours. All pairs:
//    (i, i + d) for every i.
//  * metres, consecutive: walking along the path, an index is marked each time the
//    path length since the last mark (since pose 0 for the first mark) reaches
//    delta; pairs of neighbouring marks. Note that, as in evo, pose 0 itself is not
//    a mark. All pairs: for every i the j > i whose path length from i is nearest to
//    delta, if within delta * rel_tolerance.
//  * seconds: the same two rules with elapsed time in place of path length (evo has
//    no time delta; this mirrors its path rule).
// No pair at all is an error ("try a smaller delta").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/eval/association.h"
#include "omnimapper/eval/statistics.h"

namespace omnimapper::eval {

enum class DeltaUnit { kFrames, kMeters, kSeconds };

/// "frames", "m", "s".
const char* deltaUnitName(DeltaUnit unit);
/// Accepts "frames"/"f", "m"/"meters"/"metres", "s"/"seconds".
core::Result<DeltaUnit> parseDeltaUnit(const std::string& name);

struct RpeOptions {
  double delta = 1.0;                   ///< > 0; a whole number for frames
  DeltaUnit unit = DeltaUnit::kFrames;  ///< evo's default: 1 frame
  bool all_pairs = false;               ///< every pair at distance delta, not consecutive ones
  double rel_tolerance = 0.1;           ///< all_pairs in m or s: accepted |d - delta| / delta
  bool pairs_from_reference = false;    ///< select pairs on the ground truth's poses
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

struct RpePair {
  std::size_t first;
  std::size_t second;
};

/// The pairs for `poses` (with their `stamps`, used for the seconds unit).
core::Result<std::vector<RpePair>> selectRpePairs(const std::vector<core::Pose3>& poses,
                                                  const std::vector<core::Timestamp>& stamps,
                                                  const RpeOptions& options);

struct RpeResult {
  ErrorStats translation;   ///< metres
  ErrorStats rotation_deg;  ///< degrees
  std::vector<RpePair> pairs;
  std::vector<core::Timestamp> stamps;  ///< the stamp of each pair's second pose
  std::vector<double> translation_errors;
  std::vector<double> rotation_errors_deg;
};

core::Result<RpeResult> computeRpe(const MatchedPoses& poses, const RpeOptions& options);

}  // namespace omnimapper::eval
