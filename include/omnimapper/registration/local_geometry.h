// Per-point local geometry from the k nearest neighbours: normals and the
// plane-regularised covariances GICP uses (Segal et al., RSS 2009, Sec. III, plane-to-plane).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "omnimapper/registration/cloud.h"
#include "omnimapper/registration/kd_tree.h"

namespace omnimapper::registration {

struct LocalGeometry {
  /// Unit normal per point (eigenvector of the smallest eigenvalue of the
  /// neighbourhood covariance; sign: towards the frame origin, the sensor).
  std::vector<Eigen::Vector3d> normals;
  /// Plane-regularised covariance per point: the neighbourhood's eigenvectors
  /// with eigenvalues replaced by (1, 1, epsilon), so a point is a unit disc
  /// in its local plane (unitless shape, not m^2).
  std::vector<Eigen::Matrix3d> covariances;
};

/// Normals and covariances of every point of `points` from its `k` nearest
/// neighbours in `tree` (built over the same points; k >= 3, clamped to the
/// cloud size). A neighbourhood with fewer than 3 points or no spread gets the
/// identity covariance and normal (0, 0, 1). Computed once per cloud, O(N k log N).
LocalGeometry estimateLocalGeometry(const Points& points, const KdTree& tree, std::size_t k,
                                    double epsilon = 1e-3);

}  // namespace omnimapper::registration
