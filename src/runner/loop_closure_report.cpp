#include "loop_closure_report.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <unordered_map>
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

std::size_t countUnconnectedPoses(const core::HighLevelGraph& graph,
                                  const std::map<core::Timestamp, core::Key>& trajectory) {
  if (trajectory.empty()) return 0;
  // Union-find over the trajectory's poses.
  std::unordered_map<core::Key, std::size_t> index;
  for (const auto& [t, key] : trajectory) index.emplace(key, index.size());
  std::vector<std::size_t> parent(index.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  const auto find = [&parent](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& [id, edge] : graph.edges()) {
    if (edge.plugin == "null_motion" || edge.plugin == "anchor") continue;
    std::optional<std::size_t> first;
    for (const core::Key& k : edge.vertices) {
      auto it = index.find(k);
      if (it == index.end()) continue;
      if (!first) {
        first = find(it->second);
      } else {
        parent[find(it->second)] = *first;
      }
    }
  }
  // A piece held by an absolute measurement (a GPS fix, a prior from a
  // plugin: a factor on one pose that is not the anchor) is placed by it.
  std::vector<unsigned char> absolute(parent.size(), 0);
  for (const auto& [id, edge] : graph.edges()) {
    if (edge.plugin == "null_motion" || edge.plugin == "anchor") continue;
    for (const core::Key& k : edge.vertices) {
      auto it = index.find(k);
      if (it != index.end() && edge.vertices.size() == 1) absolute[find(it->second)] = 1;
    }
  }
  const std::size_t root = find(index.at(trajectory.begin()->second));
  std::size_t n = 0;
  for (std::size_t i = 0; i < parent.size(); ++i) {
    const std::size_t r = find(i);
    n += r == root || absolute[r] ? 0 : 1;
  }
  return n;
}

}  // namespace omnimapper::runner::detail
