#include "omnimapper/core/mapper/map_snapshot.h"

namespace omnimapper::core {

Trajectory trajectoryOf(const MapSnapshot& snapshot) {
  Trajectory traj;
  traj.reserve(snapshot.trajectory.size());
  for (const auto& [t, key] : snapshot.trajectory) {
    const Variable* v = snapshot.estimates.find(key);
    if (v == nullptr) continue;  // marginalised without a retained estimate
    const Pose3 pose = v->type().kind == VariableKind::kPose2 ? liftToPose3(v->pose2()) : v->pose3();
    traj.append(t, pose);  // std::map order: strictly increasing stamps
  }
  return traj;
}

}  // namespace omnimapper::core
