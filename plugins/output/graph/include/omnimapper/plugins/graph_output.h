// GraphOutput ("graph"): exports the optimised factor graph. See
// docs/plugins/graph.md.
//
//   <basename>.g2o   the pose graph for g2o-compatible tools (io::writeG2o):
//                    VERTEX_SE2 / VERTEX_SE3:QUAT per pose (vertex id = pose
//                    index n of X(n), optimised estimate), FIX for poses held
//                    constant, EDGE_SE2 / EDGE_SE3:QUAT per between factor
//                    (odometry, loop closures, null motion) with its
//                    information. Factors g2o cannot hold (priors, GPS
//                    positions, landmarks) are left out and counted in the log.
//   <basename>.dot   GraphViz, from HighLevelGraph::writeDot (every factor, clusters).
//   <basename>.json  the HighLevelGraph as JSON (HighLevelGraph::writeJson).
// All written atomically (temporary file + rename) in onFinish, and after
// each optimisation with write_on_update. Runs on the Mapper's commit thread.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/core/plugin/file_output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct GraphOutputOptions : core::FileOutputOptions {
  GraphOutputOptions() : FileOutputOptions("graph") {}
  bool g2o = true;
  bool dot = true;
  bool json = true;
};

class GraphOutput : public core::FileOutputPlugin<GraphOutputOptions> {
 public:
  using FileOutputPlugin::FileOutputPlugin;
  static core::Result<GraphOutputOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/<type>.md holds schema().table()).
  static const core::ParamSchema<GraphOutputOptions>& schema();

  /// The pose-graph part of a snapshot (see the file comment); `skipped`
  /// receives the number of factors left out.
  static core::PoseGraph poseGraphOf(const core::MapSnapshot& snapshot, std::size_t* skipped);

 private:
  core::Status write(const core::MapSnapshot& snapshot) override;
};

/// Registers "graph" as an output plugin. Error when already registered.
core::Status registerGraphOutput(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
