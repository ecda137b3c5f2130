// KdTree: exact nearest-neighbour queries over a fixed set of 3D points
// (nanoflann's KDTreeSingleIndexAdaptor behind a small interface; nanoflann
// stays out of this header).
//
// Ownership: the tree reads the points in place. The caller keeps the point
// buffer alive and unchanged for the tree's lifetime (moving the std::vector
// that owns it is fine: the heap buffer does not move). Queries are const and
// may run concurrently; construction is single-threaded.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "omnimapper/registration/cloud.h"

namespace omnimapper::registration {

class KdTree {
 public:
  /// Builds the tree over `points` (finite points only; may be empty, then
  /// every query finds nothing).
  explicit KdTree(const Points& points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  std::size_t size() const;

  /// The nearest point within sqrt(max_sq_dist) of `query`: true and its
  /// index / squared distance (m^2), or false when none is that close.
  bool nearest(const Eigen::Vector3d& query, double max_sq_dist, std::size_t* index,
               double* sq_dist) const;

  /// Up to k nearest points, closest first, into `indices` / `sq_dists`
  /// (resized to the number found: min(k, size())).
  void knn(const Eigen::Vector3d& query, std::size_t k, std::vector<std::size_t>* indices,
           std::vector<double>* sq_dists) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omnimapper::registration
