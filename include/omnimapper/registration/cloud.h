// Point clouds for registration: plain Eigen points (double precision, metres,
// in the frame the caller names), plus the checks every entry point applies.
//
// NaN/inf points are never passed to the algorithms: finitePoints() drops
// them and counts them, and checkCloud() turns an empty, all-NaN or too-small
// cloud into a Status error that says which cloud and how many points it had.
// Everything here is a free function on values: thread-safe, no state.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/sensor_data.h"

namespace omnimapper::registration {

/// A point cloud: points in one frame, metres. Unorganised (order carries no meaning).
using Points = std::vector<Eigen::Vector3d>;

/// The finite points of `points`; `*dropped` (when given) receives how many
/// were dropped because a coordinate was NaN or infinite.
Points finitePoints(const Points& points, std::size_t* dropped = nullptr);

/// The finite points of a core::PointCloud (organised clouds are flattened,
/// their NaN pixels dropped and counted in `*dropped`).
Points toPoints(const core::PointCloud& cloud, std::size_t* dropped = nullptr);

/// Ok when `points` (already filtered to finite points) has at least
/// `min_points` points. Otherwise an error naming `what` ("source", a file
/// name): "empty", "all N points are NaN/inf" (when `dropped_nan` equals the
/// input size) or "only N finite points (at least M needed)".
core::Status checkCloud(const Points& points, std::size_t min_points, const std::string& what,
                        std::size_t dropped_nan = 0);

/// T * p for every point.
Points transformPoints(const Eigen::Isometry3d& T, const Points& points);

}  // namespace omnimapper::registration
