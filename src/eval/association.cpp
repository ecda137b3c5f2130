#include "omnimapper/eval/association.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>

namespace omnimapper::eval {

std::string AssociationOptions::validate() const {
  if (!(max_diff_s >= 0.0) || !std::isfinite(max_diff_s)) {
    return "max_diff_s must be a finite number of seconds >= 0";
  }
  if (!std::isfinite(offset_s)) {
    return "offset_s must be a finite number of seconds";
  }
  return {};
}

std::vector<AssociatedPair> associate(const core::Trajectory& gt, const core::Trajectory& est,
                                      const AssociationOptions& options) {
  const auto max_diff = static_cast<std::int64_t>(std::llround(options.max_diff_s * 1e9));
  const auto offset = static_cast<std::int64_t>(std::llround(options.offset_s * 1e9));
  // Candidates within the window. Both trajectories are sorted, so the window of
  // estimated stamps for one ground-truth stamp is found by binary search.
  struct Candidate {
    std::int64_t diff;
    std::size_t gt, est;
  };
  std::vector<Candidate> candidates;
  const auto& ep = est.poses();
  for (std::size_t i = 0; i < gt.size(); ++i) {
    // est stamp s matches when |gt - (s + offset)| <= max_diff.
    const std::int64_t centre = gt.stamp(i).nanoseconds() - offset;
    const core::Timestamp lo(centre - max_diff);
    auto it = std::lower_bound(
        ep.begin(), ep.end(), lo,
        [](const core::StampedPose3& p, core::Timestamp t) { return p.stamp < t; });
    for (; it != ep.end() && it->stamp.nanoseconds() <= centre + max_diff; ++it) {
      const std::int64_t d = it->stamp.nanoseconds() - centre;
      candidates.push_back({d < 0 ? -d : d, i, static_cast<std::size_t>(it - ep.begin())});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.diff, a.gt, a.est) < std::tie(b.diff, b.gt, b.est);
  });
  std::vector<char> gt_used(gt.size(), 0), est_used(est.size(), 0);
  std::vector<AssociatedPair> pairs;
  for (const Candidate& c : candidates) {
    if (gt_used[c.gt] || est_used[c.est]) {
      continue;
    }
    gt_used[c.gt] = 1;
    est_used[c.est] = 1;
    pairs.push_back({c.gt, c.est});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const AssociatedPair& a, const AssociatedPair& b) { return a.gt < b.gt; });
  return pairs;
}

MatchedPoses matchPoses(const core::Trajectory& gt, const core::Trajectory& est,
                        const std::vector<AssociatedPair>& pairs) {
  MatchedPoses m;
  m.stamps.reserve(pairs.size());
  m.gt.reserve(pairs.size());
  m.est.reserve(pairs.size());
  for (const AssociatedPair& p : pairs) {
    m.stamps.push_back(gt.stamp(p.gt));
    m.gt.push_back(gt.pose(p.gt));
    m.est.push_back(est.pose(p.est));
  }
  return m;
}

}  // namespace omnimapper::eval
