#include "omnimapper/core/mapper/map_snapshot.h"

namespace omnimapper::core {

Pose3 poseAsPose3(const Variable& pose) {
  return pose.type().kind == VariableKind::kPose2 ? liftToPose3(pose.pose2()) : pose.pose3();
}

Trajectory trajectoryOf(const MapSnapshot& snapshot) {
  Trajectory traj;
  traj.reserve(snapshot.trajectory.size());
  for (const auto& [t, key] : snapshot.trajectory) {
    const Variable* v = snapshot.estimates.find(key);
    if (v == nullptr) continue;  // marginalised without a retained estimate
    traj.append(t, poseAsPose3(*v));  // std::map order: strictly increasing stamps
  }
  return traj;
}

}  // namespace omnimapper::core
