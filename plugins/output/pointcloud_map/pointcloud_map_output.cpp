#include "omnimapper/plugins/pointcloud_map_output.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <unordered_map>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"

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

namespace {

// One input point for the voxel filter: world position and, if known, colour.
struct MapPoint {
  Eigen::Vector3d w;
  bool has_rgb = false;
  std::uint32_t rgb = 0;
};

// The points of one attached datum in its sensor frame (with colour when it
// has one); false for data the map does not use.
template <typename Emit>
bool forEachPoint(const core::RawData& data, const PointCloudMapOptions& o, Emit emit) {
  if (const auto* cloud = dynamic_cast<const core::PointCloud*>(&data)) {
    const bool rgb = cloud->rgb.size() == cloud->points.size();
    for (std::size_t i = 0; i < cloud->points.size(); ++i) {
      if (cloud->points[i].allFinite()) emit(cloud->points[i], rgb, rgb ? cloud->rgb[i] : 0u);
    }
    return true;
  }
  if (const auto* f = dynamic_cast<const core::RgbdFrame*>(&data)) {
    // Pinhole back-projection of the depth image (x right, y down, z forward).
    const auto& k = f->intrinsics;
    const std::uint32_t w = f->depth.width, h = f->depth.height;
    if (f->depth.depth.size() != static_cast<std::size_t>(w) * h || !(k.fx > 0.0) ||
        !(k.fy > 0.0)) {
      return false;
    }
    const bool rgb = f->color.format == core::Image::Format::kRgb8 && f->color.width == w &&
                     f->color.height == h && f->color.bytes.size() == 3u * w * h;
    const auto step = static_cast<std::uint32_t>(o.rgbd_stride);
    for (std::uint32_t v = 0; v < h; v += step) {
      for (std::uint32_t u = 0; u < w; u += step) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        const float z = f->depth.depth[i];
        if (!std::isfinite(z) || z <= 0.0f || z > o.rgbd_max_depth) continue;
        const Eigen::Vector3f p(static_cast<float>((u - k.cx) * z / k.fx),
                                static_cast<float>((v - k.cy) * z / k.fy), z);
        std::uint32_t c = 0;
        if (rgb) {
          const std::uint8_t* px = &f->color.bytes[3 * i];
          c = (std::uint32_t{px[0]} << 16) | (std::uint32_t{px[1]} << 8) | px[2];
        }
        emit(p, rgb, c);
      }
    }
    return true;
  }
  return false;
}

}  // namespace

Result<ColoredCloud> buildColoredPointCloudMap(const core::MapSnapshot& snapshot,
                                               const PointCloudMapOptions& options,
                                               PointCloudMapStats* stats) {
  PointCloudMapStats st;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d rgb_sum = Eigen::Vector3d::Zero();
    std::size_t n = 0, n_rgb = 0;
  };
  // Cells in first-hit order (deterministic output); the map holds each
  // voxel's position in `cells`.
  std::vector<Cell> cells;
  std::unordered_map<VoxelIndex, std::size_t, VoxelIndexHash> slot;
  bool any_rgb = false;
  Status error = Status::Ok();
  for (const core::AttachedData& a : *snapshot.attached) {
    if (!options.sensors.empty() && std::find(options.sensors.begin(), options.sensors.end(),
                                              a.sensor) == options.sensors.end()) {
      continue;
    }
    if (a.data == nullptr) continue;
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
    const bool used = forEachPoint(
        *a.data, options, [&](const Eigen::Vector3f& p, bool has_rgb, std::uint32_t rgb) {
          if (!error) return;
          const Eigen::Vector3d w = T_world_sensor * p.cast<double>();
          auto [it, inserted] = slot.try_emplace(voxelIndexOf(w, options.voxel), cells.size());
          if (inserted) {
            cells.emplace_back();
            if (cells.size() > static_cast<std::size_t>(options.max_points)) {
              error = Status::Error("pointcloud_map: the map exceeds max_points = " +
                                    std::to_string(options.max_points) + " at voxel " +
                                    core::formatNumber(options.voxel) +
                                    " m (raise max_points or voxel)");
              return;
            }
          }
          Cell& cell = cells[it->second];
          cell.sum += w;
          ++cell.n;
          if (has_rgb) {
            cell.rgb_sum += Eigen::Vector3d((rgb >> 16) & 0xff, (rgb >> 8) & 0xff, rgb & 0xff);
            ++cell.n_rgb;
            any_rgb = true;
          }
          ++st.input_points;
        });
    if (!error) return error;
    if (used) ++st.clouds;
  }
  ColoredCloud out;
  out.points.reserve(cells.size());
  const bool color = options.color && any_rgb;
  for (const Cell& c : cells) {
    out.points.push_back((c.sum / static_cast<double>(c.n)).cast<float>());
    if (!color) continue;
    const Eigen::Vector3d m = c.n_rgb > 0
                                  ? Eigen::Vector3d(c.rgb_sum / static_cast<double>(c.n_rgb))
                                  : Eigen::Vector3d(128.0, 128.0, 128.0);
    const auto byte = [](double x) {
      return static_cast<std::uint32_t>(std::lround(std::clamp(x, 0.0, 255.0)));
    };
    out.rgb.push_back((byte(m.x()) << 16) | (byte(m.y()) << 8) | byte(m.z()));
  }
  st.points = out.points.size();
  if (stats != nullptr) *stats = st;
  return out;
}

Result<std::vector<Eigen::Vector3f>> buildPointCloudMap(const core::MapSnapshot& snapshot,
                                                        const PointCloudMapOptions& options,
                                                        PointCloudMapStats* stats) {
  PointCloudMapOptions o = options;
  o.color = false;
  auto map = buildColoredPointCloudMap(snapshot, o, stats);
  if (!map.ok()) return map.status();
  return std::move(map->points);
}

Status writePcd(const std::filesystem::path& path, const std::vector<Eigen::Vector3f>& points) {
  return writePcd(path, ColoredCloud{points, {}});
}

Status writePly(const std::filesystem::path& path, const std::vector<Eigen::Vector3f>& points) {
  return writePly(path, ColoredCloud{points, {}});
}

namespace {

// One colour per point, or none.
Status checkColours(const ColoredCloud& cloud) {
  if (cloud.rgb.empty() || cloud.rgb.size() == cloud.points.size()) return Status::Ok();
  return Status::Error("pointcloud_map: " + std::to_string(cloud.rgb.size()) + " colours for " +
                       std::to_string(cloud.points.size()) + " points");
}

// `content` (the header) then the binary body: per point x, y, z as float32
// and, with colours, `colour_bytes` bytes that put_colour(rgb, dst) writes;
// x86/ARM little-endian, as both formats say.
template <typename PutColour>
Status writeBinaryCloud(const std::filesystem::path& path, const ColoredCloud& cloud,
                        std::string content, std::size_t colour_bytes, PutColour put_colour) {
  if (cloud.rgb.empty()) {
    content += binaryFloats(cloud.points);
    return io::writeFileAtomic(path, content);
  }
  const std::size_t header = content.size();
  const std::size_t stride = 12 + colour_bytes;
  content.resize(header + cloud.points.size() * stride);
  char* dst = content.data() + header;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    std::memcpy(dst, cloud.points[i].data(), 12);
    put_colour(cloud.rgb[i], dst + 12);
    dst += stride;
  }
  return io::writeFileAtomic(path, content);
}

}  // namespace

Status writePcd(const std::filesystem::path& path, const ColoredCloud& cloud) {
  if (Status s = checkColours(cloud); !s) return s;
  const bool rgb = !cloud.rgb.empty();
  const std::string n = std::to_string(cloud.points.size());
  std::string content = std::string("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n") +
                        (rgb ? "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                             : "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n") +
                        "WIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n +
                        "\nDATA binary\n";
  // rgb is the uint32 bit pattern stored in a float field (PCL's PointXYZRGB layout).
  return writeBinaryCloud(path, cloud, std::move(content), 4,
                          [](std::uint32_t c, char* dst) { std::memcpy(dst, &c, 4); });
}

Status writePly(const std::filesystem::path& path, const ColoredCloud& cloud) {
  if (Status s = checkColours(cloud); !s) return s;
  const bool rgb = !cloud.rgb.empty();
  std::string content =
      "ply\nformat binary_little_endian 1.0\ncomment omnimapper pointcloud_map\n"
      "element vertex " +
      std::to_string(cloud.points.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n" +
      (rgb ? "property uchar red\nproperty uchar green\nproperty uchar blue\n" : "") +
      "end_header\n";
  return writeBinaryCloud(path, cloud, std::move(content), 3, [](std::uint32_t c, char* dst) {
    dst[0] = static_cast<char>((c >> 16) & 0xff);
    dst[1] = static_cast<char>((c >> 8) & 0xff);
    dst[2] = static_cast<char>(c & 0xff);
  });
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
    s.flag("color", &O::color, "write per-point colour (rgb) when the data has it");
    s.integer("rgbd_stride", &O::rgbd_stride, 1, 1000,
              "pixel step of the RGB-D frames' back-projection");
    s.real("rgbd_max_depth", &O::rgbd_max_depth, core::ParamRange::openLow(0.0, 1000.0), "m",
           "farther RGB-D depth is not mapped");
  });
}

Result<PointCloudMapOptions> PointCloudMapOutput::optionsFrom(const core::ParameterMap& p) {
  return schema().read(p);
}

Status PointCloudMapOutput::write(const core::MapSnapshot& snapshot) {
  auto map = buildColoredPointCloudMap(snapshot, options_, &stats_);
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
  return detail::registerOutput<PointCloudMapOutput>(registry, "pointcloud_map");
}

}  // namespace omnimapper::plugins
