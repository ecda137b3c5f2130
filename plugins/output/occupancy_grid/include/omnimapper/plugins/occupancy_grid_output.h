// OccupancyGridOutput ("occupancy_grid"): rebuilds a 2D log-odds occupancy
// grid from the keyframe scans attached to the poses (MapSnapshot::attached,
// filled by plugins through Mapper::attachSensorData) at their OPTIMISED
// poses, and writes it in the ROS map_server convention. See
// docs/plugins/occupancy_grid.md.
//
//   <output_dir>/<basename>.pgm    P5, 8-bit: 0 occupied, 254 free, 205 unknown;
//                                  row 0 = top of the map (largest y)
//   <output_dir>/<basename>.png    8-bit greyscale, the same pixels
//   <output_dir>/<basename>.yaml   image, resolution, origin [x, y, 0.0] (lower-left
//                                  pixel corner), negate 0, occupied_thresh, free_thresh
// Every file is written atomically (io::writeFileAtomic); the YAML last.
//
// Payloads: core::LaserScan (planar: the sensor pose is projected to x, y,
// yaw) and core::PointCloud (points inside [z_min, z_max] in the base frame,
// projected to the plane). Other payloads are skipped and counted.
//
// Frames: T_world_sensor = estimate(pose key) * T_base_sensor(stamp), with
// T_base_sensor from MapSnapshot::sensor_frames (the Mapper's SensorFrames);
// a sensor without an entry is at the base (identity). Pose2 estimates are
// lifted to SE(3) (z = 0).
//
// Written in onFinish (once); with write_on_update also after every
// optimisation. Each write rebuilds the whole grid (the poses moved):
// O(beams x range / resolution), ~0.1 s for the Intel lab dataset. Runs on
// the Mapper's commit thread. Errors are Status, nothing throws.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/occupancy_grid.h"

namespace omnimapper::plugins {

struct OccupancyGridOptions {
  std::filesystem::path output_dir = ".";
  std::string basename = "map";
  bool pgm = true;  ///< <basename>.pgm (+ .yaml)
  bool png = true;  ///< <basename>.png (the YAML names it when pgm is off)
  bool write_on_update = false;
  /// Attached data of these sensor ids only; empty = every sensor.
  std::vector<std::string> sensors;

  double resolution = 0.05;          ///< m per cell, (0, 100]
  OccupancyModel model;              ///< log-odds hit / miss / clamping
  double occupied_threshold = 0.65;  ///< p above: occupied (map_server occupied_thresh)
  double free_threshold = 0.196;     ///< p below: free (map_server free_thresh)
  /// m; > 0 treats returns at or beyond it as no-return beams (on top of the
  /// scan's own max_range); 0 = the scan's max_range only.
  double max_range = 0.0;
  /// m; > 0 lets no-return beams clear the cells up to this distance
  /// (capped by max_range when set); 0 = no-return beams change nothing.
  double max_free_range = 0.0;
  double margin = 1.0;  ///< m of unknown border around the data, >= 0
  /// Memory budget of the grid: at most this many cells (8 bytes each while
  /// building, plus 1-2 for the images), [1e4, OccupancyGrid::kMaxCells].
  int max_cells = 50'000'000;
  /// Point clouds: the z band (m, base frame) of the points that are mapped.
  double z_min = -std::numeric_limits<double>::infinity();
  double z_max = std::numeric_limits<double>::infinity();

  /// Error message, empty when valid (the ranges of
  /// OccupancyGridOutput::schema(), occupied_threshold > free_threshold,
  /// z_min < z_max); `key` (when given) receives the offending parameter.
  std::string validate(std::string* key = nullptr) const;
};

/// What one grid build used (for logs and tests).
struct OccupancyGridStats {
  std::size_t scans = 0;            ///< attached items inserted
  std::size_t rays = 0;             ///< beams inserted (returns + clearing beams)
  std::size_t skipped_sensor = 0;   ///< attached items of sensors not selected
  std::size_t skipped_no_pose = 0;  ///< pose key without an estimate in the snapshot
  std::size_t skipped_payload = 0;  ///< neither LaserScan nor PointCloud (or null)
  std::size_t ignored_beams = 0;    ///< NaN / below min_range / no return, not clearing
};

class OccupancyGridOutput : public core::OutputPlugin {
 public:
  OccupancyGridOutput(std::string name, OccupancyGridOptions options)
      : name_(std::move(name)), options_(std::move(options)) {}
  /// Parses and validates the parameters (docs/plugins/occupancy_grid.md).
  static core::Result<OccupancyGridOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/occupancy_grid.md holds schema().table()).
  static const core::ParamSchema<OccupancyGridOptions>& schema();

  std::string name() const override { return name_; }
  core::Status onUpdate(const core::MapSnapshot& snapshot) override;
  core::Status onFinish(const core::MapSnapshot& snapshot) override;

  /// The grid of the snapshot's attached data at the optimised poses. Error
  /// when nothing usable is attached (the message says what was found), when
  /// the extent exceeds OccupancyGrid::kMaxCells, or for a sensor whose
  /// extrinsic cannot be evaluated. `stats` is filled on error too.
  static core::Result<OccupancyGrid> build(const core::MapSnapshot& snapshot,
                                           const OccupancyGridOptions& options,
                                           OccupancyGridStats* stats = nullptr);

  /// The file texts (exposed for tests): PGM header + pixels, and the YAML.
  static std::string pgmOf(const OccupancyGrid& grid, const std::vector<std::uint8_t>& pixels);
  static std::string yamlOf(const OccupancyGrid& grid, const OccupancyGridOptions& options,
                            const std::string& image_file);

 private:
  // Builds and writes the files; `final` false (an update) skips quietly
  // while nothing is mappable yet.
  core::Status write(const core::MapSnapshot& snapshot, bool final) const;

  const std::string name_;
  const OccupancyGridOptions options_;
};

/// Registers "occupancy_grid" as an output plugin. Error when already registered.
core::Status registerOccupancyGridOutput(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
