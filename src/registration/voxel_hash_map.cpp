#include "omnimapper/registration/voxel_hash_map.h"

#include <tsl/robin_map.h>

#include <Eigen/Eigenvalues>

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
  if (!(planarity_ratio > 0.0 && planarity_ratio < 1.0)) {
    return core::Status::Error("voxel_hash_map: planarity_ratio must be in (0, 1), got " +
                               std::to_string(planarity_ratio));
  }
  if (!(max_range > 0.0)) {
    return core::Status::Error("voxel_hash_map: max_range must be > 0 m, got " +
                               std::to_string(max_range));
  }
  return core::Status::Ok();
}

namespace {

struct Voxel {
  Points points;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // zero: not planar (or normals off)
  bool changed = false;  // within add(): a point arrived, the normal is due
};

// The plane normal of a voxel's points, or zero when they are not planar:
// fewer than 5 points, a smallest eigenvalue of their covariance that is not
// below `ratio` times the middle one (a blob, a corner), or a middle one below
// `min_spread2` (m^2): a line, such as a pole or one ring's arc on the
// ground, whose plane is not determined however thin it is.
Eigen::Vector3d planeNormal(const Points& points, double ratio, double min_spread2) {
  if (points.size() < 5) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : points) C.noalias() += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d& ev = es.eigenvalues();  // ascending
  if (!(ev(1) >= min_spread2) || !(ev(0) < ratio * ev(1))) return Eigen::Vector3d::Zero();
  return es.eigenvectors().col(0).normalized();
}

}  // namespace

struct VoxelHashMap::Impl {
  tsl::robin_map<VoxelKey, Voxel, VoxelKeyHash> voxels;
  double inv_voxel = 1.0;
  std::size_t count = 0;
};

VoxelHashMap::VoxelHashMap(const VoxelHashMapOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  // Clamp rather than fail: the constructor has no error channel, and the
  // header asks callers to validate() first.
  if (!(options_.voxel_size > 0.0) || !std::isfinite(options_.voxel_size)) options_.voxel_size = 1.0;
  options_.max_points_per_voxel = std::max<std::size_t>(1, options_.max_points_per_voxel);
  if (!(options_.planarity_ratio > 0.0 && options_.planarity_ratio < 1.0)) {
    options_.planarity_ratio = 0.1;
  }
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
  std::vector<VoxelKey> changed;
  for (const auto& p : points) {
    const VoxelKey key = voxelKeyOf(p, impl_->inv_voxel);
    Voxel& voxel = impl_->voxels[key];
    // KISS-ICP keeps the first points of a voxel and drops later ones: the
    // map stays anchored to where the surface was first seen.
    if (voxel.points.size() < options_.max_points_per_voxel) {
      if (voxel.points.empty()) voxel.points.reserve(options_.max_points_per_voxel);
      voxel.points.push_back(p);
      ++impl_->count;
      if (options_.normals && !voxel.changed) {
        voxel.changed = true;
        changed.push_back(key);  // a key, not a pointer: inserting may rehash
      }
    }
  }
  // The patch must extend over a tenth of the voxel in its second direction
  // (variance of (0.1 voxel)^2, about the spread of points 0.35 voxel apart).
  const double min_spread = 0.1 * options_.voxel_size;
  for (const VoxelKey& key : changed) {
    Voxel& v = impl_->voxels.find(key).value();
    v.normal = planeNormal(v.points, options_.planarity_ratio, min_spread * min_spread);
    v.changed = false;
  }
}

void VoxelHashMap::removeFarFrom(const Eigen::Vector3d& origin) {
  const double r2 = options_.max_range * options_.max_range;
  for (auto it = impl_->voxels.begin(); it != impl_->voxels.end();) {
    const Points& voxel = it->second.points;
    if (voxel.empty() || (voxel.front() - origin).squaredNorm() > r2) {
      impl_->count -= voxel.size();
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
                           Eigen::Vector3d* point, double* sq_dist,
                           Eigen::Vector3d* normal) const {
  const VoxelKey c = voxelKeyOf(query, impl_->inv_voxel);
  double best = max_sq_dist;
  const Eigen::Vector3d* found = nullptr;
  const Voxel* found_voxel = nullptr;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        auto it = impl_->voxels.find(VoxelKey(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it == impl_->voxels.end()) continue;
        for (const auto& p : it->second.points) {
          const double d = (p - query).squaredNorm();
          if (d <= best) {
            best = d;
            found = &p;
            found_voxel = &it->second;
          }
        }
      }
    }
  }
  if (found == nullptr) return false;
  *point = *found;
  *sq_dist = best;
  if (normal != nullptr) *normal = found_voxel->normal;
  return true;
}

Points VoxelHashMap::points() const {
  Points out;
  out.reserve(impl_->count);
  for (const auto& [key, voxel] : impl_->voxels) {
    out.insert(out.end(), voxel.points.begin(), voxel.points.end());
  }
  return out;
}

}  // namespace omnimapper::registration
