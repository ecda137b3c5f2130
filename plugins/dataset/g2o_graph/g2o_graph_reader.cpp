#include "omnimapper/plugins/g2o_graph_reader.h"

#include <algorithm>
#include <cmath>

#include "omnimapper/core/graph/key.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "reader_params.h"

namespace omnimapper::plugins {

Result<G2oGraphOptions> G2oGraphReader::optionsFrom(const core::ParameterMap& p) {
  if (Status s = p.checkKnownKeys({"path", "error_policy", "period", "repair_information"}); !s) {
    return s;
  }
  G2oGraphOptions o;
  auto path = p.getString("path");
  if (!path.ok()) return path.status();
  o.file = *path;
  // error_policy is reserved (the runner always passes it); a graph file has
  // no stamps to be out of order, so every value is accepted and unused.
  auto policy = p.getString("error_policy", "fail");
  if (!policy.ok()) return policy.status();
  if (auto parsed = io::parseOrderPolicy(*policy); !parsed.ok()) {
    return Status::Error(p.describeKey("error_policy") + ": " + parsed.error());
  }
  detail::ParamReader r(p);
  r.real("period", &o.period_s, 0.0, 1e6, false);
  r.flag("repair_information", &o.repair_information);
  if (!r.ok()) return r.status();
  return o;
}

Result<std::unique_ptr<G2oGraphReader>> G2oGraphReader::open(const G2oGraphOptions& options) {
  if (options.file.empty()) return Status::Error("g2o_graph: no graph file given (path)");
  if (!(options.period_s > 0.0 && options.period_s <= 1e6) ||
      std::llround(options.period_s * 1e9) < 1) {
    return Status::Error("g2o_graph: period must be in [1e-9, 1e6] s");
  }
  io::GraphReadOptions read;
  if (options.repair_information) read.information_policy = io::InformationPolicy::kRepair;
  auto graph = io::readGraphFile(options.file, read);
  if (!graph.ok()) return Status::Error("g2o_graph: " + graph.error());

  std::unique_ptr<G2oGraphReader> r(new G2oGraphReader());
  r->options_ = options;
  r->graph_ = std::move(graph).value();
  r->ids_ = r->graph_.vertexIds();
  if (r->ids_.empty()) {
    return Status::Error("g2o_graph: " + options.file.string() + ": no vertices or edges");
  }
  for (std::size_t i = 0; i < r->ids_.size(); ++i) r->index_[r->ids_[i]] = i;

  // Chain edges: the first edge (file order) joining each consecutive pair.
  const auto& edges = r->graph_.edges;
  r->chain_.assign(edges.size(), false);
  std::vector<bool> pair_claimed(r->ids_.size(), false);  // by the earlier vertex
  std::vector<std::vector<std::size_t>> ending_at(r->ids_.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const std::size_t a = r->index_.at(edges[e].from), b = r->index_.at(edges[e].to);
    if (a == b) {
      return Status::Error("g2o_graph: " + options.file.string() + ": edge " + std::to_string(e) +
                           " joins vertex " + std::to_string(edges[e].from) +
                           " to itself (expected two distinct vertices)");
    }
    const std::size_t lo = std::min(a, b), hi = std::max(a, b);
    if (hi == lo + 1 && !pair_claimed[lo]) {
      pair_claimed[lo] = true;
      r->chain_[e] = true;
    }
    ending_at[hi].push_back(e);
  }
  // At stamp t_k: the edges ending at k, nearest other vertex first (the
  // chain edge leads, so graph_odometry knows T_k-1_k before any plugin asks
  // the Mapper for the pose at t_k), then the vertex k.
  for (std::size_t k = 0; k < r->ids_.size(); ++k) {
    auto& list = ending_at[k];
    std::stable_sort(list.begin(), list.end(), [&](std::size_t x, std::size_t y) {
      const std::size_t ox = std::min(r->index_.at(edges[x].from), r->index_.at(edges[x].to));
      const std::size_t oy = std::min(r->index_.at(edges[y].from), r->index_.at(edges[y].to));
      if (ox != oy) return ox > oy;
      return r->chain_[x] && !r->chain_[y];
    });
    for (std::size_t e : list) r->order_.push_back({true, e});
    r->order_.push_back({false, k});
  }
  // One sensor; the stamps follow the order (an edge has its later vertex's).
  std::vector<core::StreamIndex::Entry> entries;
  entries.reserve(r->order_.size());
  for (std::size_t i = 0; i < r->order_.size(); ++i) {
    entries.push_back({r->itemStamp(r->order_[i]), 0, static_cast<std::uint32_t>(i)});
  }
  r->setStreamIndex(core::StreamIndex({kGraphSensor}, std::move(entries)));
  return r;
}

Timestamp G2oGraphReader::vertexStamp(std::size_t index) const {
  const std::int64_t period_ns = std::llround(options_.period_s * 1e9);
  return Timestamp(static_cast<std::int64_t>(index) * period_ns);
}

Timestamp G2oGraphReader::itemStamp(const Item& item) const {
  if (!item.is_edge) return vertexStamp(item.index);
  const auto& edge = graph_.edges[item.index];
  return vertexStamp(std::max(index_.at(edge.from), index_.at(edge.to)));
}

core::Element G2oGraphReader::indexedElement(const core::StreamIndex::Entry& entry) const {
  core::Element e;
  e.location.path = options_.file.string();
  e.location.index = entry.record;
  return e;
}

Result<std::shared_ptr<const core::RawData>> G2oGraphReader::loadRaw(const core::Element& element) {
  const std::size_t position = element.location.index;
  if (position == core::ElementLocation::kUnset || position >= order_.size()) {
    return Status::Error("g2o_graph: element " + std::to_string(element.id) +
                         " has no valid location (" + element.location.toString() + ")");
  }
  const Item& item = order_[position];
  if (!item.is_edge) {
    auto v = std::make_shared<G2oVertexData>();
    v->dimension = graph_.dimension;
    v->id = ids_[item.index];
    v->index = item.index;
    if (graph_.initial.contains(core::X(v->id))) v->initial = graph_.initial.at(core::X(v->id));
    return std::shared_ptr<const core::RawData>(std::move(v));
  }
  const core::PoseGraphEdge& edge = graph_.edges[item.index];
  auto d = std::make_shared<G2oEdgeData>();
  d->dimension = graph_.dimension;
  d->from = edge.from;
  d->to = edge.to;
  d->from_index = index_.at(edge.from);
  d->to_index = index_.at(edge.to);
  d->from_stamp = vertexStamp(d->from_index);
  d->to_stamp = vertexStamp(d->to_index);
  d->edge_index = item.index;
  d->z2 = edge.z2;
  d->z3 = edge.z3;
  d->information = edge.information;
  d->chain = chain_[item.index];
  return std::shared_ptr<const core::RawData>(std::move(d));
}

}  // namespace omnimapper::plugins
