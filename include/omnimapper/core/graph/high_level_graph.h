// HighLevelGraph: the factor graph as the user sees it (ModuSLAM section
// III-C), independent of the solver's internal state -- for inspection,
// export and output plugins.
//
//   vertices  one per variable: key, type, current estimate, optimisable
//             (false when held constant), time when it belongs to one;
//   edges     one per backend factor: the backend FactorId, the vertices it
//             joins, the factor type, the measurement as a vector, its
//             covariance (tangent units), the source element ids (no raw
//             data), the time or time range, and the plugin that made it;
//   clusters  the variables of one time instance (pose, velocity, IMU bias)
//             with its timestamp (or time range).
//
// Queries by time, by type and by plugin return pointers into the graph that
// stay valid until the next mutation. Exports: GraphViz dot (clusters as dot
// subgraphs; unary and n-ary factors as small factor nodes) and JSON.
//
// Not thread-safe; the Mapper mutates it on its commit thread and hands
// copies to output plugins (MapSnapshot::graph).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/factor_metadata.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core {

struct GraphVertex {
  Key key;
  VariableType type;
  Variable estimate;
  bool optimisable = true;
  std::optional<Timestamp> time;  ///< for variables of a time instance
};

struct GraphEdge {
  FactorId id = 0;
  std::vector<Key> vertices;
  std::string factor_type;      ///< Factor::typeName(), e.g. "BetweenPose3"
  Eigen::VectorXd measurement;  ///< empty when unknown
  Eigen::MatrixXd covariance;   ///< of the factor's error (NoiseModel::covariance)
  std::vector<ElementId> source_elements;
  TimeRange time;
  std::string plugin;
  bool loop_closure = false;
};

struct VertexCluster {
  TimeRange time;
  std::vector<Key> keys;  ///< in insertion order (pose first when created by the Mapper)
};

class HighLevelGraph {
 public:
  /// Inserts or replaces the vertex with the same key.
  void addVertex(GraphVertex vertex);
  bool removeVertex(Key key);
  /// Removes the vertex, every edge that touches it and its cluster entry
  /// (an emptied cluster goes too); returns the removed edges. What a
  /// bounded-history Mapper does with a variable the backend marginalised.
  std::vector<GraphEdge> retireVertex(Key key);
  /// False when the key is unknown.
  bool setEstimate(Key key, const Variable& estimate);
  bool setOptimisable(Key key, bool optimisable);

  /// Inserts or replaces the edge with the same id.
  void addEdge(GraphEdge edge);
  /// False when the id is unknown.
  bool removeEdge(FactorId id);

  /// Adds `key` to the cluster of time instance `t` (created on first use).
  void addToCluster(Timestamp t, Key key);
  /// Adds `key` to a cluster spanning `range` (keyed by range.start).
  void addToCluster(const TimeRange& range, Key key);

  const GraphVertex* vertex(Key key) const;
  const GraphEdge* edge(FactorId id) const;
  const VertexCluster* clusterAt(Timestamp t) const;
  std::size_t numVertices() const { return vertices_.size(); }
  std::size_t numEdges() const { return edges_.size(); }
  std::size_t numClusters() const { return clusters_.size(); }
  const std::map<Key, GraphVertex>& vertices() const { return vertices_; }
  const std::map<FactorId, GraphEdge>& edges() const { return edges_; }
  const std::map<Timestamp, VertexCluster>& clusters() const { return clusters_; }

  // Queries (results sorted by key / id / time).
  std::vector<const GraphVertex*> verticesOfKind(VariableKind kind) const;
  /// Vertices whose time lies in `range`.
  std::vector<const GraphVertex*> verticesInTime(const TimeRange& range) const;
  /// Edges whose time overlaps `range`. O(E).
  std::vector<const GraphEdge*> edgesInTime(const TimeRange& range) const;
  std::vector<const GraphEdge*> edgesOfPlugin(const std::string& plugin) const;
  std::vector<const GraphEdge*> edgesOfType(const std::string& factor_type) const;
  std::vector<const GraphEdge*> edgesOf(Key key) const;
  std::vector<const VertexCluster*> clustersInTime(const TimeRange& range) const;
  /// Edge counts per plugin name.
  std::map<std::string, std::size_t> edgeCountByPlugin() const;
  std::size_t numLoopClosures() const;

  /// GraphViz (undirected graph; binary edges drawn between their vertices,
  /// other arities through a point-shaped factor node; clusters as subgraphs).
  void writeDot(std::ostream& os) const;
  std::string toDot() const;
  /// {"vertices": [...], "edges": [...], "clusters": [...]}; numbers with 17
  /// significant digits, NaN/Inf as null, times as integer nanoseconds.
  void writeJson(std::ostream& os) const;
  std::string toJson() const;

 private:
  std::map<Key, GraphVertex> vertices_;
  std::map<FactorId, GraphEdge> edges_;
  std::map<Timestamp, VertexCluster> clusters_;
  std::unordered_map<std::string, std::set<FactorId>> by_plugin_;
  std::unordered_map<Key, std::set<FactorId>> by_vertex_;
};

/// The edge of a core factor: its keys, type name, measurement (read from the
/// core's factor types, else metadata.measurement), error covariance and the
/// metadata's provenance; `fallback_time` when the metadata has no time.
GraphEdge makeGraphEdge(FactorId id, const Factor& factor, const FactorMetadata& metadata,
                        const TimeRange& fallback_time);

/// Escapes a string for a JSON string literal (quotes not included).
std::string jsonEscape(const std::string& text);

}  // namespace omnimapper::core
