// TrajectoryOutput ("trajectory"): writes the optimised trajectory -- the
// committed poses T_world_base in time order -- as TUM and/or KITTI files
// (io::writeTum / io::writeKitti, atomic: temporary file + rename). See
// docs/plugins/trajectory.md.
//
//   <output_dir>/<basename>.tum         t x y z qx qy qz qw (t in seconds, exact to 1 ns)
//   <output_dir>/<basename>.kitti       12 numbers per pose, [R|t] row-major
//   <output_dir>/<basename>.times.txt   one stamp per KITTI line (seconds)
// 2D maps are written lifted to SE(3) (z = 0, yaw rotation).
//
// every_measurement (2D): also a pose at every measurement a front end
// tracked between keyframes (core::PoseTrack2 attached to the keyframes, as
// scan_matcher_2d does): the optimised keyframe pose composed with the
// tracked motion, blended towards the optimised next keyframe (see
// denseTrajectoryOf), so evaluations at measurement stamps (the Kuemmerle
// relations) see the estimate instead of an interpolation between keyframes.
//
// Written in onFinish (once); with write_on_update also after every
// optimisation, so a long run can be watched and an interruption loses
// nothing already optimised. Runs on the Mapper's commit thread.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/plugin/file_output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct TrajectoryOutputOptions : core::FileOutputOptions {
  TrajectoryOutputOptions() : FileOutputOptions("trajectory") {}
  bool tum = true;
  bool kitti = false;
  bool every_measurement = false;  ///< also the tracked poses between keyframes (2D)
};

class TrajectoryOutput : public core::FileOutputPlugin<TrajectoryOutputOptions> {
 public:
  using FileOutputPlugin::FileOutputPlugin;
  static core::Result<TrajectoryOutputOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/<type>.md holds schema().table()).
  static const core::ParamSchema<TrajectoryOutputOptions>& schema();

  /// The snapshot's trajectory as T_world_base poses (Pose2 lifted to SE(3)).
  static core::Trajectory trajectoryOf(const core::MapSnapshot& snapshot);
  /// trajectoryOf plus a pose at every entry of the core::PoseTrack2 items of
  /// snapshot.attached (2D snapshots; others: trajectoryOf). An entry at
  /// stamp t of the track of keyframe k, tracked as T_k_t, with the next
  /// keyframe n tracked as T_k_n, is the interpolation (core::interpolate) of
  /// the forward estimate X_k T_k_t and the backward one X_n T_k_n^-1 T_k_t
  /// at the fraction of the path (the time when the path is under 1 cm) from
  /// k to n, so the track meets both optimised keyframes. A keyframe stamp
  /// always keeps the keyframe's own estimate.
  static core::Trajectory denseTrajectoryOf(const core::MapSnapshot& snapshot);

 private:
  core::Status write(const core::MapSnapshot& snapshot) override;
};

/// Registers "trajectory" as an output plugin. Error when already registered.
core::Status registerTrajectoryOutput(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
