// GraphOdometryPlugin ("graph_odometry") and GraphEdgesPlugin
// ("graph_edges"): the plugins that turn the elements of the "g2o_graph"
// reader (g2o_graph_reader.h) back into the file's pose graph inside the
// Mapper. See docs/plugins/g2o_graph.md.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/pose_plugin.h"

namespace omnimapper::plugins {

/// Parameters of graph_odometry (docs/plugins/g2o_graph.md).
struct GraphOdometryOptions {
  std::vector<std::string> sensors{"graph"};  ///< kGraphSensor; an empty list means it too
};

/// Parameters of graph_edges (docs/plugins/g2o_graph.md).
struct GraphEdgesOptions {
  std::vector<std::string> sensors{"graph"};  ///< kGraphSensor; an empty list means it too
  core::RobustKernel kernel;                  ///< on every factor; none by default
  bool include_chain = false;                 ///< also the chain edges
};

/// "graph_odometry": a pose source from the chain edges. relativePose(t0, t1)
/// is Available when t0, t1 are the stamps of consecutive vertices i, i+1
/// whose chain edge it has received: T_i_i+1 (the measurement, inverted for
/// an edge stored i+1 -> i) with covariance information^-1 (2D x, y, theta;
/// 3D x, y, z, quaternion vector, as pose_plugin.h requires). NotYetAvailable
/// while t1 is past the newest element received; Never otherwise (no chain
/// edge, stamps that are not consecutive vertices). It also creates the pose
/// of every vertex element it receives (Mapper::getSymbolAtTime), so
/// vertices without other edges are still in the map.
///
/// Thread-safety: relativePose() may run concurrently with process() (one
/// mutex; never held while calling the Mapper).
class GraphOdometryPlugin : public core::PosePlugin {
 public:
  /// Parameters: sensors (default "graph").
  static core::Result<std::unique_ptr<GraphOdometryPlugin>> create(
      std::string name, const core::ParameterMap& params);
  static const core::ParamSchema<GraphOdometryOptions>& schema();

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return sensors_; }
  core::Status start(core::MapperContext& context) override;
  /// Error for raw data that is not G2oVertexData/G2oEdgeData, or a graph
  /// dimension different from the Mapper's.
  core::Status process(const core::Element& element) override;
  core::RelativeMotion relativePose(core::Timestamp t0, core::Timestamp t1) const override;

  std::size_t chainEdges() const;

 private:
  struct Link {
    core::Timestamp t1;
    core::Variable T_0_1;
    Eigen::MatrixXd covariance;
  };
  GraphOdometryPlugin(std::string name, std::vector<std::string> sensors)
      : name_(std::move(name)), sensors_(std::move(sensors)) {}

  const std::string name_;
  const std::vector<std::string> sensors_;
  core::MapperContext* context_ = nullptr;
  mutable std::mutex mutex_;
  std::map<core::Timestamp, Link> links_;  ///< by the stamp of the earlier vertex
  std::optional<core::Timestamp> latest_;  ///< newest element stamp received
};

/// "graph_edges": every edge that is not a chain edge becomes a
/// BetweenPose2Factor / BetweenPose3Factor between the poses at its vertices'
/// stamps, with the file's information (robust kernel optional). Edges
/// between non-consecutive vertices are flagged as loop closures. Vertex
/// elements create their pose. With `include_chain: true` it adds the chain
/// edges too (for runs without graph_odometry).
/// Works on the run-loop thread (no worker).
class GraphEdgesPlugin : public core::MeasurementPlugin {
 public:
  /// Parameters: sensors (default "graph"), robust (none | huber:a | cauchy:a
  /// | geman_mcclure:a, default none), include_chain (default false).
  static core::Result<std::unique_ptr<GraphEdgesPlugin>> create(std::string name,
                                                                const core::ParameterMap& params);
  static const core::ParamSchema<GraphEdgesOptions>& schema();

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return sensors_; }
  core::Status start(core::MapperContext& context) override;
  /// Adds the edge's factor. Error for foreign raw data, a dimension that is
  /// not the Mapper's, or an information matrix the noise model refuses.
  core::Status process(const core::Element& element) override;

  std::size_t edgesAdded() const { return added_; }

 private:
  GraphEdgesPlugin(std::string name, std::vector<std::string> sensors, core::RobustKernel kernel,
                   bool include_chain)
      : name_(std::move(name)),
        sensors_(std::move(sensors)),
        kernel_(kernel),
        include_chain_(include_chain) {}

  const std::string name_;
  const std::vector<std::string> sensors_;
  const core::RobustKernel kernel_;
  const bool include_chain_;
  core::MapperContext* context_ = nullptr;
  std::size_t added_ = 0;
};

}  // namespace omnimapper::plugins
