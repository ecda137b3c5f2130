#include "loop_closure_report.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::runner::detail {

namespace {

// The loop's measurement as SE(3): BetweenPose3 stores (x y z qx qy qz qw),
// BetweenPose2 (x y theta), lifted with z = 0 and a yaw rotation.
std::optional<core::Pose3> measuredPose(const core::GraphEdge& e) {
  if (e.measurement.size() == 7) return core::Pose3::fromArray(e.measurement.data());
  if (e.measurement.size() == 3) {
    return core::Pose3(
        Eigen::Quaterniond(Eigen::AngleAxisd(e.measurement(2), Eigen::Vector3d::UnitZ())),
        Eigen::Vector3d(e.measurement(0), e.measurement(1), 0.0));
  }
  return std::nullopt;
}

}  // namespace

LoopClosureCounts evaluateLoopClosures(const core::HighLevelGraph& graph,
                                       const core::Trajectory& reference,
                                       const core::Trajectory& trajectory) {
  LoopClosureCounts out;
  // Newer-end stamps of the true positives.
  std::vector<core::Timestamp> found;
  for (const auto& [id, e] : graph.edges()) {
    if (!e.loop_closure || e.vertices.size() != 2) continue;
    const core::GraphVertex* a = graph.vertex(e.vertices[0]);
    const core::GraphVertex* b = graph.vertex(e.vertices[1]);
    const std::optional<core::Pose3> z = measuredPose(e);
    if (a == nullptr || b == nullptr || !a->time || !b->time || !z) continue;
    const auto gi = reference.interpolate(*a->time);
    const auto gj = reference.interpolate(*b->time);
    if (!gi || !gj) continue;
    ++out.loops;
    const core::Pose3 err = gi->between(*gj).between(*z);
    const double angle_deg = core::rotationAngle(err.rotation()) * 180.0 / M_PI;
    if (err.translation().norm() <= kLoopMaxTranslation && angle_deg <= kLoopMaxRotationDeg) {
      ++out.true_positives;
      found.push_back(std::max(*a->time, *b->time));
    }
  }
  // Ground-truth positions of the trajectory's poses, in time order.
  std::vector<std::pair<core::Timestamp, Eigen::Vector3d>> gt;
  gt.reserve(trajectory.size());
  for (const core::StampedPose3& p : trajectory) {
    if (const auto g = reference.interpolate(p.stamp)) gt.emplace_back(p.stamp, g->translation());
  }
  const double r2 = kRevisitRadius * kRevisitRadius;
  bool in_revisit = false;
  core::Timestamp start;
  core::Timestamp last;
  auto close = [&] {
    ++out.revisits;
    if (std::any_of(found.begin(), found.end(),
                    [&](core::Timestamp t) { return !(t < start) && !(last < t); })) {
      ++out.revisits_found;
    }
  };
  for (std::size_t j = 0; j < gt.size(); ++j) {
    bool revisit = false;
    for (std::size_t i = 0; i < j && !revisit; ++i) {
      if (core::secondsBetween(gt[i].first, gt[j].first) < kRevisitGap) break;
      revisit = (gt[j].second - gt[i].second).squaredNorm() <= r2;
    }
    if (revisit) {
      if (!in_revisit) start = gt[j].first;
      last = gt[j].first;
      in_revisit = true;
    } else if (in_revisit) {
      close();
      in_revisit = false;
    }
  }
  if (in_revisit) close();
  return out;
}

}  // namespace omnimapper::runner::detail
