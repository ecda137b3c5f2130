// PointCloudMapOutput ("pointcloud_map"): the keyframe clouds that plugins
// attached to their poses (MapperContext::attachSensorData: lidar_odometry,
// ...), placed in the world at the optimised poses, merged and voxel-filtered
// (one centroid per voxel), written as binary PCD and/or binary PLY:
//
//   <output_dir>/<basename>.pcd   PCL's binary PCD v0.7, fields x y z (float32)
//   <output_dir>/<basename>.ply   binary_little_endian PLY 1.0, x y z (float32)
//
// T_world_sensor = estimate(pose) * T_base_sensor(stamp) (snapshot.sensor_frames).
// Because the map is rebuilt from the snapshot every time, it always follows
// the latest poses: after a loop closure the next write places every
// keyframe at its corrected pose.
//
// Written atomically in onFinish; with write_on_update also after every
// optimisation (costly for big maps: every attached cloud is re-transformed).
// Point clouds (core::PointCloud) are used as they are; RGB-D frames
// (core::RgbdFrame, e.g. rgbd_odometry's keyframes) are back-projected on a
// pixel grid (rgbd_stride, depth up to rgbd_max_depth) with the colour of
// each pixel; laser scans and other data are skipped. When any point has a
// colour (PointCloud::rgb or an RGB-D frame with colour) and `color` is on,
// each voxel's colour is the mean of its points' and the files carry it:
// PCD field rgb (float-packed 0x00RRGGBB, PCL's convention), PLY uchar red
// green blue (points without a colour count as grey). `sensors` limits the map to some sensors
// (empty: all). Threads: the Mapper's commit thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/plugin/file_output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct PointCloudMapOptions : core::FileOutputOptions {
  PointCloudMapOptions() : FileOutputOptions("map") {}
  bool pcd = true;
  bool ply = false;
  double voxel = 0.2;                ///< m, > 0: one point per voxel in the written map
  std::vector<std::string> sensors;  ///< attached sensors used; empty: every point cloud
  /// A budget against unbounded maps: more points than this after filtering is an error (>= 1).
  int max_points = 50'000'000;
  bool color = true;            ///< write per-point colour when the data has it
  int rgbd_stride = 2;          ///< pixel step of the RGB-D back-projection (>= 1)
  double rgbd_max_depth = 4.0;  ///< m, farther RGB-D depth is not mapped
};

/// A map with optional colour (one 0x00RRGGBB per point, or empty).
struct ColoredCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint32_t> rgb;
};

/// Statistics of one map build.
struct PointCloudMapStats {
  std::size_t clouds = 0;        ///< attached clouds used
  std::size_t input_points = 0;  ///< their points before the voxel filter
  std::size_t points = 0;        ///< in the map
};

/// Builds the world-frame map of `snapshot` (every attached point cloud at its
/// pose, voxel-filtered). Error when a sensor extrinsic is missing for a stamp
/// or the map exceeds max_points.
core::Result<std::vector<Eigen::Vector3f>> buildPointCloudMap(const core::MapSnapshot& snapshot,
                                                              const PointCloudMapOptions& options,
                                                              PointCloudMapStats* stats = nullptr);

/// buildPointCloudMap with colour: `rgb` is filled when any input point has
/// one and options.color is set.
core::Result<ColoredCloud> buildColoredPointCloudMap(const core::MapSnapshot& snapshot,
                                                     const PointCloudMapOptions& options,
                                                     PointCloudMapStats* stats = nullptr);

/// Atomic binary PCD / PLY writers (x y z float32, plus colour when
/// cloud.rgb is not empty).
core::Status writePcd(const std::filesystem::path& path, const ColoredCloud& cloud);
core::Status writePly(const std::filesystem::path& path, const ColoredCloud& cloud);
core::Status writePcd(const std::filesystem::path& path,
                      const std::vector<Eigen::Vector3f>& points);
core::Status writePly(const std::filesystem::path& path,
                      const std::vector<Eigen::Vector3f>& points);

class PointCloudMapOutput : public core::FileOutputPlugin<PointCloudMapOptions> {
 public:
  using FileOutputPlugin::FileOutputPlugin;
  static core::Result<PointCloudMapOptions> optionsFrom(const core::ParameterMap& params);
  static const core::ParamSchema<PointCloudMapOptions>& schema();

  const PointCloudMapStats& lastStats() const { return stats_; }

 private:
  core::Status write(const core::MapSnapshot& snapshot) override;
  PointCloudMapStats stats_;
};

core::Status registerPointCloudMapOutput(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
