#include "omnimapper/core/data/trajectory.h"

#include <algorithm>
#include <string>
#include <utility>

namespace omnimapper::core {

namespace {

bool stampLess(const StampedPose3& p, Timestamp t) { return p.stamp < t; }

}  // namespace

Result<Trajectory> Trajectory::fromPoses(std::vector<StampedPose3> poses) {
  for (std::size_t i = 1; i < poses.size(); ++i) {
    if (!(poses[i - 1].stamp < poses[i].stamp)) {
      return Status::Error("Trajectory: pose " + std::to_string(i) + " at " +
                           poses[i].stamp.toString() + " s is not after pose " +
                           std::to_string(i - 1) + " at " + poses[i - 1].stamp.toString() +
                           " s (stamps must be strictly increasing)");
    }
  }
  Trajectory t;
  t.poses_ = std::move(poses);
  return t;
}

Status Trajectory::append(Timestamp stamp, const Pose3& pose) {
  if (!poses_.empty() && !(poses_.back().stamp < stamp)) {
    return Status::Error("Trajectory: stamp " + stamp.toString() + " s is not after the last " +
                         poses_.back().stamp.toString() + " s");
  }
  poses_.push_back({stamp, pose});
  return Status::Ok();
}

std::optional<std::size_t> Trajectory::find(Timestamp t) const {
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t, stampLess);
  if (it == poses_.end() || it->stamp != t) {
    return std::nullopt;
  }
  return static_cast<std::size_t>(it - poses_.begin());
}

std::optional<std::size_t> Trajectory::nearest(Timestamp t, std::int64_t max_diff_ns) const {
  if (poses_.empty()) {
    return std::nullopt;
  }
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t, stampLess);
  std::size_t best = 0;
  std::int64_t best_diff = 0;
  bool found = false;
  // The nearest is either the first stamp >= t or the one before it.
  if (it != poses_.begin()) {
    const auto prev = it - 1;
    best = static_cast<std::size_t>(prev - poses_.begin());
    best_diff = nanosecondsBetween(prev->stamp, t);
    found = true;
  }
  if (it != poses_.end()) {
    const std::int64_t d = nanosecondsBetween(t, it->stamp);
    if (!found || d < best_diff) {
      best = static_cast<std::size_t>(it - poses_.begin());
      best_diff = d;
      found = true;
    }
  }
  if (!found || best_diff > max_diff_ns) {
    return std::nullopt;
  }
  return best;
}

std::optional<Pose3> Trajectory::interpolate(Timestamp t) const {
  if (poses_.empty() || t < poses_.front().stamp || t > poses_.back().stamp) {
    return std::nullopt;
  }
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t, stampLess);
  if (it->stamp == t) {
    return it->pose;
  }
  const auto prev = it - 1;  // exists: t > front().stamp
  return core::interpolate(prev->stamp, prev->pose, it->stamp, it->pose, t);
}

std::vector<double> Trajectory::cumulativeDistances() const {
  std::vector<double> d(poses_.size(), 0.0);
  for (std::size_t i = 1; i < poses_.size(); ++i) {
    d[i] = d[i - 1] + (poses_[i].pose.translation() - poses_[i - 1].pose.translation()).norm();
  }
  return d;
}

double Trajectory::length() const {
  const std::vector<double> d = cumulativeDistances();
  return d.empty() ? 0.0 : d.back();
}

Trajectory Trajectory::transformed(const Pose3& T_new_world) const {
  Trajectory out;
  out.poses_.reserve(poses_.size());
  for (const StampedPose3& p : poses_) {
    out.poses_.push_back({p.stamp, T_new_world * p.pose});
  }
  return out;
}

}  // namespace omnimapper::core
