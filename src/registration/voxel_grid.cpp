#include "omnimapper/registration/voxel_grid.h"

#include <tsl/robin_map.h>

#include <cmath>

#include "voxel_key.h"

namespace omnimapper::registration {

Points voxelDownsample(const Points& points, double voxel_size) {
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) return points;
  // Sum and count per voxel; the slot index keeps first-hit order so the
  // output does not depend on the hash map's iteration order.
  struct Cell {
    Eigen::Vector3d sum;
    std::size_t count;
  };
  std::vector<Cell> cells;
  tsl::robin_map<VoxelKey, std::size_t, VoxelKeyHash> slot;
  slot.reserve(points.size() / 4 + 1);
  const double inv = 1.0 / voxel_size;
  for (const auto& p : points) {
    const VoxelKey key = voxelKeyOf(p, inv);
    auto [it, inserted] = slot.try_emplace(key, cells.size());
    if (inserted) {
      cells.push_back({p, 1});
    } else {
      Cell& c = cells[it->second];
      c.sum += p;
      ++c.count;
    }
  }
  Points out;
  out.reserve(cells.size());
  for (const Cell& c : cells) out.push_back(c.sum / static_cast<double>(c.count));
  return out;
}

}  // namespace omnimapper::registration
