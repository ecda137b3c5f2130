// A pose-graph file (g2o or TORO, 2D or 3D) as a pseudo-dataset, so a
// backend-only run goes through `omnimapper run` and the Mapper
// (docs/plugins/g2o_graph.md):
//
//   reader "g2o_graph"          G2oGraphReader: the graph's vertices and edges
//                               as elements of the one sensor "graph"
//   pose plugin "graph_odometry" answers relativePose(t_i, t_i+1) from the
//                               chain edge between consecutive vertices, so
//                               the Mapper's trajectory is connected and
//                               initialised by composing it
//   measurement "graph_edges"   every other edge as a between factor on the
//                               poses at its vertices' stamps
// With both plugins the Mapper's graph has exactly the file's edges (plus
// the anchor), so a batch run reaches the χ² of `omnimapper optimize`.
//
// Elements. The vertices, sorted by id, are numbered i = 0, 1, ...; vertex i
// has stamp i * period. Each edge is stamped at the later of its two
// vertices. At one stamp t_k the edges ending at vertex k come first,
// ordered by their other vertex, nearest first (so the chain edge k-1 -> k
// leads), then file order; then the vertex k itself. Element ids are that
// order. Payloads: G2oVertexData for vertices, G2oEdgeData for edges.
//
// The chain edge of vertices i, i+1 is the first edge in file order that
// joins them (either direction); G2oEdgeData::chain marks it. Other edges
// between the same pair are ordinary edges.
//
// The whole graph is read at open() (io::readGraphFile; errors name
// file:line); payloads are built from it on demand, so laziness and the
// memory budget work as for other readers. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/graph_file.h"

namespace omnimapper::plugins {

/// The sensor id of every element the g2o_graph reader yields.
inline constexpr const char* kGraphSensor = "graph";

/// Raw data of a vertex element.
struct G2oVertexData : core::RawData {
  int dimension = 2;                      ///< 2 (Pose2) or 3 (Pose3)
  std::uint64_t id = 0;                   ///< the file's vertex id
  std::size_t index = 0;                  ///< position in id order (stamp = index * period)
  std::optional<core::Variable> initial;  ///< the file's VERTEX estimate, when it has one

  std::size_t byteSize() const override { return sizeof(*this); }
};

/// Raw data of an edge element: T_from_to measured with its information.
struct G2oEdgeData : core::RawData {
  int dimension = 2;
  std::uint64_t from = 0, to = 0;            ///< the file's vertex ids
  std::size_t from_index = 0, to_index = 0;  ///< their positions in id order
  core::Timestamp from_stamp, to_stamp;      ///< their element stamps
  std::size_t edge_index = 0;                ///< position in the file's edge list
  core::Pose2 z2;                            ///< measurement, 2D
  core::Pose3 z3;                            ///< measurement, 3D
  /// 3x3 (x, y, theta) or 6x6 (x, y, z, qx, qy, qz), as in the file (g2o order).
  Eigen::MatrixXd information;
  bool chain = false;  ///< the chain edge of two consecutive vertices (graph_odometry's)

  std::size_t byteSize() const override {
    return sizeof(*this) + static_cast<std::size_t>(information.size()) * sizeof(double);
  }
};

struct G2oGraphOptions {
  std::filesystem::path file;  ///< the .g2o / TORO .graph file
  double period_s = 1.0;       ///< s between consecutive vertex stamps, (0, 1e6]
  /// Repair non-positive-definite information matrices (eigenvalue clamp)
  /// instead of failing.
  bool repair_information = false;
};

class G2oGraphReader : public core::DatasetReader {
 public:
  /// Reads the graph. Error for a missing or malformed file (file:line) or a
  /// graph without vertices.
  static core::Result<std::unique_ptr<G2oGraphReader>> open(const G2oGraphOptions& options);
  /// Options from reader parameters (path, period, repair_information;
  /// error_policy is accepted and unused: the file has no stamps to order).
  static core::Result<G2oGraphOptions> optionsFrom(const core::ParameterMap& params);

  std::vector<std::string> sensors() const override { return {kGraphSensor}; }

  const core::PoseGraph& graph() const { return graph_; }
  /// The stamp of vertex `index` (position in id order).
  core::Timestamp vertexStamp(std::size_t index) const;

 protected:
  core::Element indexedElement(const core::StreamIndex::Entry& entry) const override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  struct Item {
    bool is_edge = false;
    std::size_t index = 0;  ///< vertex position or edge index
  };

  G2oGraphReader() = default;
  core::Timestamp itemStamp(const Item& item) const;

  G2oGraphOptions options_;
  core::PoseGraph graph_;
  std::vector<std::uint64_t> ids_;              ///< vertex ids, sorted
  std::map<std::uint64_t, std::size_t> index_;  ///< id -> position
  std::vector<bool> chain_;                     ///< per edge
  std::vector<Item> order_;
};

/// Registers the reader "g2o_graph", the pose plugin "graph_odometry" and the
/// measurement plugin "graph_edges". Error when one is already registered.
core::Status registerG2oGraphPlugins(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
