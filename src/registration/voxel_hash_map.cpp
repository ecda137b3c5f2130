#include "omnimapper/registration/voxel_hash_map.h"

#include <tsl/robin_map.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxel_key.h"

namespace omnimapper::registration {

core::Status VoxelHashMapOptions::validate() const {
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) {
    return core::Status::Error("voxel_hash_map: voxel_size must be > 0 m, got " +
                               std::to_string(voxel_size));
  }
  if (max_points_per_voxel < 1) {
    return core::Status::Error("voxel_hash_map: max_points_per_voxel must be >= 1");
  }
  if (!(max_range > 0.0)) {
    return core::Status::Error("voxel_hash_map: max_range must be > 0 m, got " +
                               std::to_string(max_range));
  }
  return core::Status::Ok();
}

struct VoxelHashMap::Impl {
  tsl::robin_map<VoxelKey, Points, VoxelKeyHash> voxels;
  double inv_voxel = 1.0;
  std::size_t count = 0;
};

VoxelHashMap::VoxelHashMap(const VoxelHashMapOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  // Clamp rather than fail: the constructor has no error channel, and the
  // header asks callers to validate() first.
  if (!(options_.voxel_size > 0.0) || !std::isfinite(options_.voxel_size)) options_.voxel_size = 1.0;
  options_.max_points_per_voxel = std::max<std::size_t>(1, options_.max_points_per_voxel);
  if (!(options_.max_range > 0.0)) options_.max_range = std::numeric_limits<double>::max();
  impl_->inv_voxel = 1.0 / options_.voxel_size;
}

VoxelHashMap::~VoxelHashMap() = default;
VoxelHashMap::VoxelHashMap(VoxelHashMap&&) noexcept = default;
VoxelHashMap& VoxelHashMap::operator=(VoxelHashMap&&) noexcept = default;

bool VoxelHashMap::empty() const { return impl_->count == 0; }
std::size_t VoxelHashMap::numVoxels() const { return impl_->voxels.size(); }
std::size_t VoxelHashMap::size() const { return impl_->count; }

void VoxelHashMap::add(const Points& points) {
  for (const auto& p : points) {
    Points& voxel = impl_->voxels[voxelKeyOf(p, impl_->inv_voxel)];
    // KISS-ICP keeps the first points of a voxel and drops later ones: the
    // map stays anchored to where the surface was first seen.
    if (voxel.size() < options_.max_points_per_voxel) {
      if (voxel.empty()) voxel.reserve(options_.max_points_per_voxel);
      voxel.push_back(p);
      ++impl_->count;
    }
  }
}

void VoxelHashMap::removeFarFrom(const Eigen::Vector3d& origin) {
  const double r2 = options_.max_range * options_.max_range;
  for (auto it = impl_->voxels.begin(); it != impl_->voxels.end();) {
    if (it->second.empty() || (it->second.front() - origin).squaredNorm() > r2) {
      impl_->count -= it->second.size();
      it = impl_->voxels.erase(it);
    } else {
      ++it;
    }
  }
}

void VoxelHashMap::update(const Points& points, const Eigen::Vector3d& origin) {
  add(points);
  removeFarFrom(origin);
}

void VoxelHashMap::clear() {
  impl_->voxels.clear();
  impl_->count = 0;
}

bool VoxelHashMap::nearest(const Eigen::Vector3d& query, double max_sq_dist,
                           Eigen::Vector3d* point, double* sq_dist) const {
  const VoxelKey c = voxelKeyOf(query, impl_->inv_voxel);
  double best = max_sq_dist;
  const Eigen::Vector3d* found = nullptr;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        auto it = impl_->voxels.find(VoxelKey(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it == impl_->voxels.end()) continue;
        for (const auto& p : it->second) {
          const double d = (p - query).squaredNorm();
          if (d <= best) {
            best = d;
            found = &p;
          }
        }
      }
    }
  }
  if (found == nullptr) return false;
  *point = *found;
  *sq_dist = best;
  return true;
}

Points VoxelHashMap::points() const {
  Points out;
  out.reserve(impl_->count);
  for (const auto& [key, voxel] : impl_->voxels) out.insert(out.end(), voxel.begin(), voxel.end());
  return out;
}

}  // namespace omnimapper::registration
