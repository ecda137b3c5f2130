#include "omnimapper/plugins/pointcloud_map_output.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

namespace {

// The integer voxel index of a point: exact for any coordinate (a key packed
// into fewer bits would merge voxels that are far apart).
struct VoxelIndex {
  std::int64_t x, y, z;
  bool operator==(const VoxelIndex& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoxelIndexHash {
  std::size_t operator()(const VoxelIndex& v) const {
    // The usual large-prime spatial hash (Teschner et al. 2003).
    return static_cast<std::size_t>(v.x * 73856093LL ^ v.y * 19349669LL ^ v.z * 83492791LL);
  }
};
VoxelIndex voxelIndexOf(const Eigen::Vector3d& p, double voxel) {
  return {static_cast<std::int64_t>(std::floor(p.x() / voxel)),
          static_cast<std::int64_t>(std::floor(p.y() / voxel)),
          static_cast<std::int64_t>(std::floor(p.z() / voxel))};
}

std::string binaryFloats(const std::vector<Eigen::Vector3f>& points) {
  std::string out(points.size() * 3 * sizeof(float), '\0');
  char* dst = out.data();
  for (const Eigen::Vector3f& p : points) {
    std::memcpy(dst, p.data(), 3 * sizeof(float));  // x86/ARM little-endian, as both formats say
    dst += 3 * sizeof(float);
  }
  return out;
}

}  // namespace

Result<std::vector<Eigen::Vector3f>> buildPointCloudMap(const core::MapSnapshot& snapshot,
                                                        const PointCloudMapOptions& options,
                                                        PointCloudMapStats* stats) {
  PointCloudMapStats st;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
  };
  // Cells in first-hit order (deterministic output); the map holds each
  // voxel's position in `cells`.
  std::vector<Cell> cells;
  std::unordered_map<VoxelIndex, std::size_t, VoxelIndexHash> slot;
  for (const core::AttachedData& a : *snapshot.attached) {
    if (!options.sensors.empty() && std::find(options.sensors.begin(), options.sensors.end(),
                                              a.sensor) == options.sensors.end()) {
      continue;
    }
    const auto* cloud = dynamic_cast<const core::PointCloud*>(a.data.get());
    if (cloud == nullptr) continue;
    const std::optional<core::Variable> v = snapshot.estimateOf(a.pose);
    if (!v) continue;  // marginalised without a retained estimate
    const core::Pose3 T_world_base = core::poseAsPose3(*v);
    core::Pose3 T_base_sensor;
    if (snapshot.sensor_frames->contains(a.sensor)) {
      auto T = snapshot.sensor_frames->T_base_sensor3(a.sensor, a.stamp);
      if (!T.ok()) return Status::Error("pointcloud_map: " + T.error());
      T_base_sensor = *T;
    }
    const core::Pose3 T_world_sensor = T_world_base * T_base_sensor;
    ++st.clouds;
    for (const Eigen::Vector3f& p : cloud->points) {
      if (!p.allFinite()) continue;
      const Eigen::Vector3d w = T_world_sensor * p.cast<double>();
      auto [it, inserted] = slot.try_emplace(voxelIndexOf(w, options.voxel), cells.size());
      if (inserted) {
        cells.emplace_back();
        if (cells.size() > static_cast<std::size_t>(options.max_points)) {
          return Status::Error(
              "pointcloud_map: the map exceeds max_points = " + std::to_string(options.max_points) +
              " at voxel " + core::formatNumber(options.voxel) + " m (raise max_points or voxel)");
        }
      }
      Cell& cell = cells[it->second];
      cell.sum += w;
      ++cell.n;
      ++st.input_points;
    }
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(cells.size());
  for (const Cell& c : cells) out.push_back((c.sum / static_cast<double>(c.n)).cast<float>());
  st.points = out.size();
  if (stats != nullptr) *stats = st;
  return out;
}

Status writePcd(const std::filesystem::path& path, const std::vector<Eigen::Vector3f>& points) {
  const std::string n = std::to_string(points.size());
  std::string content =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
      "TYPE F F F\nCOUNT 1 1 1\nWIDTH " +
      n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n";
  content += binaryFloats(points);
  return io::writeFileAtomic(path, content);
}

Status writePly(const std::filesystem::path& path, const std::vector<Eigen::Vector3f>& points) {
  std::string content =
      "ply\nformat binary_little_endian 1.0\ncomment omnimapper pointcloud_map\n"
      "element vertex " +
      std::to_string(points.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  content += binaryFloats(points);
  return io::writeFileAtomic(path, content);
}

const core::ParamSchema<PointCloudMapOptions>& PointCloudMapOutput::schema() {
  using O = PointCloudMapOptions;
  return detail::schemaOnce<O>("pointcloud_map", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.flagSet("formats", {{"pcd", &O::pcd}, {"ply", &O::ply}},
              "file formats: `pcd`, `ply` or both (`pcd,ply`)");
    s.real("voxel", &O::voxel, core::ParamRange::openLow(0.0, 100.0), "m",
           "one point (the centroid) per voxel of this edge");
    s.names("sensors", &O::sensors, "attached sensors to map; empty: every point cloud");
    s.integer("max_points", &O::max_points, 1, 2'000'000'000,
              "more map points than this is an error (memory bound)");
  });
}

Result<PointCloudMapOptions> PointCloudMapOutput::optionsFrom(const core::ParameterMap& p) {
  return schema().read(p);
}

Status PointCloudMapOutput::write(const core::MapSnapshot& snapshot) {
  auto map = buildPointCloudMap(snapshot, options_, &stats_);
  if (!map.ok()) return map.status();
  const std::filesystem::path base = options_.output_dir / options_.basename;
  if (options_.pcd) {
    if (Status s = writePcd(base.string() + ".pcd", *map); !s) return s;
  }
  if (options_.ply) {
    if (Status s = writePly(base.string() + ".ply", *map); !s) return s;
  }
  return Status::Ok();
}

Status registerPointCloudMapOutput(core::PluginRegistry& registry) {
  return registry.registerOutputPlugin("pointcloud_map",
                                       detail::outputFactoryOf<PointCloudMapOutput>(),
                                       PointCloudMapOutput::schema().table());
}

}  // namespace omnimapper::plugins
