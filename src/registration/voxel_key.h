// Private: integer voxel coordinates and their hash (shared by the voxel grid
// filter and the voxel hash map).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace omnimapper::registration {

using VoxelKey = Eigen::Vector3i;

inline VoxelKey voxelKeyOf(const Eigen::Vector3d& p, double inv_voxel_size) {
  return VoxelKey(static_cast<int>(std::floor(p.x() * inv_voxel_size)),
                  static_cast<int>(std::floor(p.y() * inv_voxel_size)),
                  static_cast<int>(std::floor(p.z() * inv_voxel_size)));
}

// The spatial hash of Teschner et al., "Optimized Spatial Hashing for
// Collision Detection of Deformable Objects" (VMV 2003): XOR of the
// coordinates times three large primes. Cheap and well spread for the
// small, clustered coordinates of a local map.
struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    const auto x = static_cast<std::uint32_t>(k.x());
    const auto y = static_cast<std::uint32_t>(k.y());
    const auto z = static_cast<std::uint32_t>(k.z());
    return static_cast<std::size_t>((x * 73856093u) ^ (y * 19349669u) ^ (z * 83492791u));
  }
};

}  // namespace omnimapper::registration
