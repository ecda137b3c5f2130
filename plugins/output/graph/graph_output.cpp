#include "omnimapper/plugins/graph_output.h"

#include <Eigen/Dense>

#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"

namespace omnimapper::plugins {

const core::ParamSchema<GraphOutputOptions>& GraphOutput::schema() {
  using O = GraphOutputOptions;
  return detail::schemaOnce<O>("graph", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.flagSet("formats", {{"g2o", &O::g2o}, {"dot", &O::dot}, {"json", &O::json}},
              "file formats, comma-separated");
  });
}

Result<GraphOutputOptions> GraphOutput::optionsFrom(const core::ParameterMap& p) {
  return schema().read(p);
}

core::PoseGraph GraphOutput::poseGraphOf(const core::MapSnapshot& snapshot, std::size_t* skipped) {
  core::PoseGraph g;
  g.dimension = snapshot.dimension;
  std::size_t left_out = 0;
  // Bounded history: the retired poses are vertices without their (retired)
  // factors, so the file still holds the whole trajectory.
  for (const core::FrozenPose* f : snapshot.frozen->inTimeOrder())
    g.initial.insert(core::X(f->key.index()), f->estimate());
  for (const auto& [t, key] : snapshot.trajectory) {
    if (const core::Variable* v = snapshot.estimates.find(key))
      g.initial.insert(core::X(key.index()), *v);
  }
  if (snapshot.graph) {
    for (const auto& [key, vertex] : snapshot.graph->vertices()) {
      if (key.chr() == 'x' && !vertex.optimisable) g.fixed.insert(key.index());
    }
    const std::string between = g.dimension == 2 ? "BetweenPose2" : "BetweenPose3";
    for (const auto& [id, e] : snapshot.graph->edges()) {
      const bool pose_pair = e.vertices.size() == 2 && e.vertices[0].chr() == 'x' &&
                             e.vertices[1].chr() == 'x' && g.initial.contains(e.vertices[0]) &&
                             g.initial.contains(e.vertices[1]);
      const int n = g.dimension == 2 ? 3 : 6;
      if (e.factor_type != between || !pose_pair || e.covariance.rows() != n ||
          e.measurement.size() != (g.dimension == 2 ? 3 : 7)) {
        ++left_out;
        continue;
      }
      core::PoseGraphEdge edge;
      edge.from = e.vertices[0].index();
      edge.to = e.vertices[1].index();
      if (g.dimension == 2) {
        edge.z2 = core::Pose2::fromArray(e.measurement.data());
      } else {
        edge.z3 = core::Pose3::fromArray(e.measurement.data());
      }
      // g2o stores information; the edge keeps the error covariance.
      edge.information = e.covariance.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
      edge.information = 0.5 * (edge.information + edge.information.transpose());
      g.edges.push_back(std::move(edge));
    }
  }
  if (skipped != nullptr) *skipped = left_out;
  return g;
}

Status GraphOutput::write(const core::MapSnapshot& snapshot) {
  const std::filesystem::path base = options_.output_dir / options_.basename;
  if (options_.g2o) {
    std::size_t skipped = 0;
    const core::PoseGraph g = poseGraphOf(snapshot, &skipped);
    if (Status s = io::writeG2o(base.string() + ".g2o", g); !s) return s;
    if (snapshot.final && skipped > 0) {
      core::namedLogger("plugin.graph")
          ->info(
              "graph '{}': {}.g2o holds {} of {} factors (priors, positions and other "
              "non-between factors have no g2o record; see {}.json)",
              name_, options_.basename, g.edges.size(), g.edges.size() + skipped,
              options_.basename);
    }
  }
  if (snapshot.graph && options_.dot) {
    if (Status s = io::writeFileAtomic(base.string() + ".dot", snapshot.graph->toDot()); !s)
      return s;
  }
  if (snapshot.graph && options_.json) {
    if (Status s = io::writeFileAtomic(base.string() + ".json", snapshot.graph->toJson()); !s)
      return s;
  }
  return Status::Ok();
}

Status registerGraphOutput(core::PluginRegistry& registry) {
  return detail::registerOutput<GraphOutput>(registry, "graph");
}

}  // namespace omnimapper::plugins
