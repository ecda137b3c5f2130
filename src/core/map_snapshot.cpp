#include "omnimapper/core/mapper/map_snapshot.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace omnimapper::core {

Pose3 poseAsPose3(const Variable& pose) {
  return pose.type().kind == VariableKind::kPose2 ? liftToPose3(pose.pose2()) : pose.pose3();
}

std::optional<Variable> MapSnapshot::poseAt(Timestamp t) const {
  if (auto it = trajectory.find(t); it != trajectory.end()) {
    if (const Variable* v = estimates.find(it->second)) return *v;
    return std::nullopt;
  }
  if (const FrozenPose* f = frozen->at(t)) return f->estimate();
  return std::nullopt;
}

std::optional<Variable> MapSnapshot::estimateOf(Key key) const {
  if (const Variable* v = estimates.find(key)) return *v;
  if (const FrozenPose* f = frozen->find(key)) return f->estimate();
  return std::nullopt;
}

Trajectory trajectoryOf(const MapSnapshot& snapshot) {
  // Frozen and live poses, merged by stamp: a late pose spliced into the
  // window may be older than the newest frozen one.
  std::vector<std::pair<Timestamp, Pose3>> poses;
  poses.reserve(snapshot.numPoses());
  for (const FrozenPose* f : snapshot.frozen->inTimeOrder())
    poses.emplace_back(f->time, poseAsPose3(f->estimate()));
  const std::size_t frozen = poses.size();
  for (const auto& [t, key] : snapshot.trajectory) {
    const Variable* v = snapshot.estimates.find(key);
    if (v == nullptr) continue;  // marginalised without a retained estimate
    poses.emplace_back(t, poseAsPose3(*v));
  }
  if (frozen > 0 && frozen < poses.size() && poses[frozen].first < poses[frozen - 1].first) {
    std::inplace_merge(poses.begin(), poses.begin() + static_cast<std::ptrdiff_t>(frozen),
                       poses.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  Trajectory traj;
  traj.reserve(poses.size());
  for (const auto& [t, pose] : poses) traj.append(t, pose);  // strictly increasing stamps
  return traj;
}

}  // namespace omnimapper::core
