// VoxelHashMap: a sparse local map of points in voxels, as KISS-ICP keeps it
// (Vizzo et al., RA-L 2023, Sec. III-C): at most max_points_per_voxel points
// per voxel, points beyond max_range from the robot removed, and
// nearest-neighbour queries over the 27 voxels around the query.
//
// Frames: the map's frame is the caller's (e.g. the odometry frame); add()
// takes points already in it. Not thread-safe for writes; const queries may
// run concurrently. The hash map (robin-map) stays out of this header.
#pragma once

#include <cstddef>
#include <memory>

#include "omnimapper/core/base/status.h"
#include "omnimapper/registration/cloud.h"

namespace omnimapper::registration {

struct VoxelHashMapOptions {
  double voxel_size = 1.0;              ///< m, > 0 (KISS-ICP: ~1 % of max range)
  std::size_t max_points_per_voxel = 20;  ///< >= 1
  double max_range = 100.0;              ///< m, > 0; crop radius around the robot
  /// Keep a plane normal per voxel for point-to-plane queries: the normal of
  /// the voxel's points (PCA, smallest eigenvector) when they are planar, i.e.
  /// at least 5 points, smallest / middle eigenvalue below planarity_ratio,
  /// and a middle eigenvalue of at least (0.1 voxel_size)^2 (not a line);
  /// else none. Recomputed for every voxel a point is added to.
  bool normals = false;
  double planarity_ratio = 0.1;  ///< (0, 1)

  core::Status validate() const;
};

class VoxelHashMap {
 public:
  /// Options must validate (checked: an invalid option is clamped to the
  /// nearest valid value and logged once; use validate() first).
  explicit VoxelHashMap(const VoxelHashMapOptions& options);
  ~VoxelHashMap();
  VoxelHashMap(VoxelHashMap&&) noexcept;
  VoxelHashMap& operator=(VoxelHashMap&&) noexcept;

  const VoxelHashMapOptions& options() const { return options_; }
  bool empty() const;
  /// Number of voxels / points stored.
  std::size_t numVoxels() const;
  std::size_t size() const;

  /// Adds points (map frame, finite); a point whose voxel is full is dropped.
  void add(const Points& points);
  /// Removes every voxel whose first point is farther than max_range from `origin` (map frame).
  void removeFarFrom(const Eigen::Vector3d& origin);
  /// add(points), then removeFarFrom(origin): one KISS-ICP map update.
  void update(const Points& points, const Eigen::Vector3d& origin);
  void clear();

  /// The nearest stored point within sqrt(max_sq_dist) of `query`, searched in
  /// the 3x3x3 voxels around the query's voxel (exact when sqrt(max_sq_dist)
  /// <= voxel_size). True and the point / squared distance when found. With
  /// `normal` (needs options().normals): the unit normal of the found point's
  /// voxel, or zero when that voxel is not planar.
  bool nearest(const Eigen::Vector3d& query, double max_sq_dist, Eigen::Vector3d* point,
               double* sq_dist, Eigen::Vector3d* normal = nullptr) const;

  /// Every stored point (map frame), voxel by voxel.
  Points points() const;

 private:
  struct Impl;
  VoxelHashMapOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omnimapper::registration
