// Synthetic trajectories with known ground truth for the eval tests.
#pragma once

#include <cmath>

#include "omnimapper/core/data/trajectory.h"

namespace omnimapper::eval::testing {

/// A non-planar wiggly path whose positions are whole numbers of metres (so that adding
/// a dyadic offset is exact in floating point), with varying orientation; stamps every
/// 0.1 s from 1000 s.
inline core::Trajectory integerPath(int n) {
  core::Trajectory t;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(i, (i * 7) % 5, (i * 3) % 4);
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
    (void)t.append(core::Timestamp(1000000000000LL + 100000000LL * i), core::Pose3(q, p));
  }
  return t;
}

/// A straight line along x with one metre per pose, identity rotations, 10 Hz.
inline core::Trajectory straightLine(int n, double metres_per_pose = 1.0) {
  core::Trajectory t;
  for (int i = 0; i < n; ++i) {
    (void)t.append(
        core::Timestamp(100000000LL * i),
        core::Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(metres_per_pose * i, 0, 0)));
  }
  return t;
}

/// Every pose moved by `offset` in the world frame, rotations copied bit for bit.
inline core::Trajectory translated(const core::Trajectory& in, const Eigen::Vector3d& offset) {
  core::Trajectory out;
  for (const core::StampedPose3& p : in) {
    (void)out.append(p.stamp, core::Pose3(p.pose.rotation(), p.pose.translation() + offset));
  }
  return out;
}

}  // namespace omnimapper::eval::testing
