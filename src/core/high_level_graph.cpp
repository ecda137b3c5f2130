#include "omnimapper/core/graph/high_level_graph.h"

#include <algorithm>

#include "pose_ops.h"

namespace omnimapper::core {

GraphEdge makeGraphEdge(FactorId id, const Factor& factor, const FactorMetadata& metadata,
                        const TimeRange& fallback_time) {
  GraphEdge e;
  e.id = id;
  e.vertices = factor.keys();
  e.factor_type = factor.typeName();
  e.measurement = metadata.measurement ? *metadata.measurement : detail::measurementOf(factor);
  e.covariance = factor.noiseModel().covariance();
  e.source_elements = metadata.source_elements;
  e.time = metadata.time ? *metadata.time : fallback_time;
  e.plugin = metadata.plugin;
  e.loop_closure = metadata.loop_closure;
  return e;
}

void HighLevelGraph::addVertex(GraphVertex vertex) {
  const Key key = vertex.key;
  vertices_[key] = std::move(vertex);
}

bool HighLevelGraph::removeVertex(Key key) { return vertices_.erase(key) > 0; }

std::vector<GraphEdge> HighLevelGraph::retireVertex(Key key) {
  std::vector<GraphEdge> removed;
  if (auto v = by_vertex_.find(key); v != by_vertex_.end()) {
    const std::set<FactorId> ids = v->second;  // removeEdge edits the index
    for (FactorId id : ids) {
      auto e = edges_.find(id);
      if (e == edges_.end()) continue;
      removed.push_back(e->second);
      removeEdge(id);
    }
  }
  auto it = vertices_.find(key);
  if (it == vertices_.end()) return removed;
  if (it->second.time) {
    // A cluster is keyed by its start; a range cluster started earlier may
    // hold the key too, so look in the one at or before the vertex time.
    auto c = clusters_.upper_bound(*it->second.time);
    if (c != clusters_.begin()) {
      --c;
      auto& keys = c->second.keys;
      keys.erase(std::remove(keys.begin(), keys.end(), key), keys.end());
      if (keys.empty()) clusters_.erase(c);
    }
  }
  vertices_.erase(it);
  return removed;
}

bool HighLevelGraph::setEstimate(Key key, const Variable& estimate) {
  auto it = vertices_.find(key);
  if (it == vertices_.end()) return false;
  it->second.estimate = estimate;
  return true;
}

bool HighLevelGraph::setOptimisable(Key key, bool optimisable) {
  auto it = vertices_.find(key);
  if (it == vertices_.end()) return false;
  it->second.optimisable = optimisable;
  return true;
}

void HighLevelGraph::addEdge(GraphEdge edge) {
  removeEdge(edge.id);  // keep the indices consistent on replacement
  const FactorId id = edge.id;
  by_plugin_[edge.plugin].insert(id);
  for (Key k : edge.vertices) by_vertex_[k].insert(id);
  edges_.emplace(id, std::move(edge));
}

bool HighLevelGraph::removeEdge(FactorId id) {
  auto it = edges_.find(id);
  if (it == edges_.end()) return false;
  auto p = by_plugin_.find(it->second.plugin);
  if (p != by_plugin_.end()) {
    p->second.erase(id);
    if (p->second.empty()) by_plugin_.erase(p);
  }
  for (Key k : it->second.vertices) {
    auto v = by_vertex_.find(k);
    if (v == by_vertex_.end()) continue;
    v->second.erase(id);
    if (v->second.empty()) by_vertex_.erase(v);
  }
  edges_.erase(it);
  return true;
}

void HighLevelGraph::addToCluster(Timestamp t, Key key) { addToCluster(TimeRange::at(t), key); }

void HighLevelGraph::addToCluster(const TimeRange& range, Key key) {
  auto [it, inserted] = clusters_.try_emplace(range.start, VertexCluster{range, {}});
  VertexCluster& c = it->second;
  if (!inserted && range.end > c.time.end) c.time.end = range.end;
  if (std::find(c.keys.begin(), c.keys.end(), key) == c.keys.end()) c.keys.push_back(key);
}

const GraphVertex* HighLevelGraph::vertex(Key key) const {
  auto it = vertices_.find(key);
  return it == vertices_.end() ? nullptr : &it->second;
}

const GraphEdge* HighLevelGraph::edge(FactorId id) const {
  auto it = edges_.find(id);
  return it == edges_.end() ? nullptr : &it->second;
}

const VertexCluster* HighLevelGraph::clusterAt(Timestamp t) const {
  auto it = clusters_.find(t);
  return it == clusters_.end() ? nullptr : &it->second;
}

std::vector<const GraphVertex*> HighLevelGraph::verticesOfKind(VariableKind kind) const {
  std::vector<const GraphVertex*> out;
  for (const auto& [k, v] : vertices_) {
    if (v.type.kind == kind) out.push_back(&v);
  }
  return out;
}

std::vector<const GraphVertex*> HighLevelGraph::verticesInTime(const TimeRange& range) const {
  std::vector<const GraphVertex*> out;
  for (const auto& [k, v] : vertices_) {
    if (v.time && range.contains(*v.time)) out.push_back(&v);
  }
  return out;
}

std::vector<const GraphEdge*> HighLevelGraph::edgesInTime(const TimeRange& range) const {
  std::vector<const GraphEdge*> out;
  for (const auto& [id, e] : edges_) {
    if (e.time.overlaps(range)) out.push_back(&e);
  }
  return out;
}

std::vector<const GraphEdge*> HighLevelGraph::edgesOfPlugin(const std::string& plugin) const {
  std::vector<const GraphEdge*> out;
  auto it = by_plugin_.find(plugin);
  if (it == by_plugin_.end()) return out;
  for (FactorId id : it->second) out.push_back(&edges_.at(id));
  return out;
}

std::vector<const GraphEdge*> HighLevelGraph::edgesOfType(const std::string& factor_type) const {
  std::vector<const GraphEdge*> out;
  for (const auto& [id, e] : edges_) {
    if (e.factor_type == factor_type) out.push_back(&e);
  }
  return out;
}

std::vector<const GraphEdge*> HighLevelGraph::edgesOf(Key key) const {
  std::vector<const GraphEdge*> out;
  auto it = by_vertex_.find(key);
  if (it == by_vertex_.end()) return out;
  for (FactorId id : it->second) out.push_back(&edges_.at(id));
  return out;
}

std::vector<const VertexCluster*> HighLevelGraph::clustersInTime(const TimeRange& range) const {
  std::vector<const VertexCluster*> out;
  // Clusters are keyed by start time; one spanning a range may start before
  // range.start, so ranges are checked individually (instants dominate).
  for (const auto& [t, c] : clusters_) {
    if (t > range.end) break;
    if (c.time.overlaps(range)) out.push_back(&c);
  }
  return out;
}

std::map<std::string, std::size_t> HighLevelGraph::edgeCountByPlugin() const {
  std::map<std::string, std::size_t> out;
  for (const auto& [name, ids] : by_plugin_) out[name] = ids.size();
  return out;
}

std::size_t HighLevelGraph::numLoopClosures() const {
  return static_cast<std::size_t>(std::count_if(
      edges_.begin(), edges_.end(), [](const auto& e) { return e.second.loop_closure; }));
}

}  // namespace omnimapper::core
