// omnimapper_consumer: the smallest program built against an installed
// OmniMapper. It builds a 4-pose 2D pose graph (a unit square driven
// counter-clockwise, with a loop closure back to the start), starts the
// optimiser from a perturbed guess, and solves it on the Ceres backend.
// The measurements are consistent, so the optimum has chi2 = 0: the program
// exits 0 only when the final chi2 is below 1e-6, and when the optimised
// graph survives a g2o write -> read round trip through omnimapper::io.
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "omnimapper/io/graph_file.h"

namespace core = omnimapper::core;

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "omnimapper_consumer: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main() {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kHalfPi = kPi / 2.0;
  // Ground truth T_world_xi: the corners of a unit square, heading along the edges.
  const std::vector<core::Pose2> truth = {
      {0.0, 0.0, 0.0}, {1.0, 0.0, kHalfPi}, {1.0, 1.0, kPi}, {0.0, 1.0, -kHalfPi}};
  // The optimiser starts from a perturbed guess.
  const std::vector<core::Pose2> guess = {{0.0, 0.0, 0.0},
                                          {1.2, -0.1, kHalfPi + 0.1},
                                          {0.8, 1.3, kPi - 0.2},
                                          {-0.2, 0.9, -kHalfPi + 0.15}};

  auto odometry_noise = core::NoiseModel::fromSigmas(Eigen::Vector3d(0.1, 0.1, 0.05));
  auto prior_noise = core::NoiseModel::fromSigmas(Eigen::Vector3d(1e-3, 1e-3, 1e-3));
  if (!odometry_noise) return fail("odometry noise: " + odometry_noise.error());
  if (!prior_noise) return fail("prior noise: " + prior_noise.error());

  core::BackendOptions options;  // batch mode, Levenberg-Marquardt, sparse Cholesky
  auto backend_or = omnimapper::backend::createCeresBackend(options);
  if (!backend_or) return fail("createCeresBackend: " + backend_or.error());
  std::unique_ptr<core::Backend> backend = std::move(backend_or).value();

  for (std::size_t i = 0; i < guess.size(); ++i) {
    const core::Status added =
        backend->addVariable(core::X(i), core::Variable::fromPose2(guess[i]));
    if (!added) return fail("addVariable: " + added.message());
  }

  // Prior anchoring x0, three odometry edges and the loop closure x3 -> x0.
  // Each relative measurement is z = T_i^-1 T_j of the ground truth.
  std::vector<core::FactorPtr> factors;
  factors.push_back(std::make_shared<core::PriorFactor>(
      core::X(0), core::Variable::fromPose2(truth[0]), *prior_noise));
  core::PoseGraph graph;  // the same edges, for the g2o round trip below
  graph.dimension = 2;
  const std::vector<std::pair<std::size_t, std::size_t>> edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  for (const auto& [i, j] : edges) {
    const core::Pose2 z = truth[i].between(truth[j]);
    factors.push_back(
        std::make_shared<core::BetweenPose2Factor>(core::X(i), core::X(j), z, *odometry_noise));
    core::PoseGraphEdge edge;
    edge.from = i;
    edge.to = j;
    edge.z2 = z;
    edge.information = odometry_noise->information();
    graph.edges.push_back(edge);
  }
  for (const auto& factor : factors) {
    const auto id = backend->addFactor(factor);
    if (!id) return fail("addFactor: " + id.error());
  }

  const double initial_chi2 = backend->chi2();
  const core::UpdateStats stats = backend->optimizeBatch();
  const double final_chi2 = backend->chi2();
  std::printf("poses %zu, factors %zu\n", backend->numVariables(), backend->numFactors());
  std::printf("initial chi2 %.6g, final chi2 %.6g, %d iterations, %.3f ms (%s)\n", initial_chi2,
              final_chi2, stats.iterations, stats.wall_time_s * 1e3, stats.message.c_str());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto estimate = backend->estimate(core::X(i));
    if (!estimate) return fail("no estimate for x" + std::to_string(i));
    const core::Pose2 p = estimate->pose2();
    std::printf("  x%zu  %8.5f %8.5f %8.5f   (truth %5.2f %5.2f %6.3f)\n", i, p.x(), p.y(),
                p.theta(), truth[i].x(), truth[i].y(), truth[i].theta());
  }
  if (!(final_chi2 < 1e-6)) return fail("final chi2 is not below 1e-6 on a consistent graph");

  // omnimapper::io: write the optimised graph as g2o text and read it back.
  graph.initial = backend->estimates();
  const std::string text = omnimapper::io::formatG2o(graph);
  const auto reread = omnimapper::io::parseGraph(text, "consumer.g2o");
  if (!reread) return fail("g2o round trip: " + reread.error());
  if (reread->initial.size() != truth.size() || reread->edges.size() != edges.size()) {
    return fail("g2o round trip lost vertices or edges");
  }
  std::printf("g2o round trip: %zu vertices, %zu edges\nOK\n", reread->initial.size(),
              reread->edges.size());
  return 0;
}
