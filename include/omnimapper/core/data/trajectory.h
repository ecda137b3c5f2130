// Trajectory: a time-ordered sequence of stamped poses T_world_body.
//
// Contract: timestamps are strictly increasing (no two poses share a stamp);
// append() refuses a pose that would break this and says why, so every
// Trajectory in the program satisfies it. The frames are whatever the source
// says (typically T_world_body of one robot); the type does not rename them.
// 2D sources (CARMEN, VERTEX_SE2) are lifted to SE(3) with z = 0 and a yaw
// rotation.
//
// Lookup is by exact stamp, nearest stamp within a tolerance, or geodesic
// interpolation between the two neighbours (core::interpolate). Nothing here
// extrapolates: a query outside [startTime(), endTime()] finds nothing.
// Not thread-safe for concurrent modification; const access is safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

struct StampedPose3 {
  Timestamp stamp;
  Pose3 pose;
};

class Trajectory {
 public:
  using const_iterator = std::vector<StampedPose3>::const_iterator;

  Trajectory() = default;
  /// Builds from poses that must already be strictly increasing in time;
  /// the error names the first offending index.
  static Result<Trajectory> fromPoses(std::vector<StampedPose3> poses);

  /// Appends a pose; fails (and leaves the trajectory unchanged) unless
  /// `stamp` is strictly after endTime().
  Status append(Timestamp stamp, const Pose3& pose);
  void reserve(std::size_t n) { poses_.reserve(n); }
  void clear() { poses_.clear(); }

  std::size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  const StampedPose3& operator[](std::size_t i) const { return poses_[i]; }
  Timestamp stamp(std::size_t i) const { return poses_[i].stamp; }
  const Pose3& pose(std::size_t i) const { return poses_[i].pose; }
  const_iterator begin() const { return poses_.begin(); }
  const_iterator end() const { return poses_.end(); }
  const std::vector<StampedPose3>& poses() const { return poses_; }

  /// First and last stamp; Timestamp() when empty.
  Timestamp startTime() const { return poses_.empty() ? Timestamp() : poses_.front().stamp; }
  Timestamp endTime() const { return poses_.empty() ? Timestamp() : poses_.back().stamp; }

  /// Index of the pose with exactly this stamp.
  std::optional<std::size_t> find(Timestamp t) const;
  /// Index of the pose nearest in time to t, if |stamp - t| <= max_diff_ns;
  /// on a tie the earlier pose wins.
  std::optional<std::size_t> nearest(Timestamp t, std::int64_t max_diff_ns) const;
  /// The pose at time t, interpolated geodesically between the two poses that
  /// bracket t; exact at a stored stamp; nullopt outside [startTime(), endTime()].
  std::optional<Pose3> interpolate(Timestamp t) const;

  /// Cumulative translation path length at each pose (metres); [0] == 0.
  std::vector<double> cumulativeDistances() const;
  /// Total path length in metres.
  double length() const;

  /// Every pose left-multiplied: T_new_world * T_world_body.
  Trajectory transformed(const Pose3& T_new_world) const;

 private:
  std::vector<StampedPose3> poses_;
};

}  // namespace omnimapper::core
