// `omnimapper run` (runner::runMapping) on real pose graphs through the
// g2o_graph pseudo-dataset, batch backend: the final χ² must equal that of
// the `omnimapper optimize` batch path on the same file (1e-6 relative).
// The run initialises each pose by composing the chain edges (the Mapper's
// rule); optimize starts from the file's vertices. Both must reach the same
// minimum for these graphs.
#include <gtest/gtest.h>

#include <fstream>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/run_mapping.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;

// The batch path of apps/omnimapper/optimize_command.cpp.
double optimizeChi2(const fs::path& file, std::size_t* edges) {
  auto graph = io::readGraphFile(file);
  EXPECT_TRUE(graph.ok()) << graph.error();
  *edges = graph->edges.size();
  auto factors = graph->toFactors();
  auto backend = backend::createCeresBackend(core::BackendOptions());
  for (std::uint64_t id : graph->vertexIds()) {
    EXPECT_TRUE((*backend)->addVariable(core::X(id), graph->initial.at(core::X(id))).ok());
  }
  for (std::uint64_t id : graph->fixed) EXPECT_TRUE((*backend)->setConstant(core::X(id), true).ok());
  for (const auto& f : *factors) EXPECT_TRUE((*backend)->addFactor(f).ok());
  (*backend)->optimizeBatch();
  return (*backend)->chi2();
}

void expectSameChi2(const std::string& name, int dimension) {
  const fs::path file = testing::dataPath("posegraph/" + name);
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file.string();
  const fs::path dir = testing::scratchDir("g2o_graph_dataset_" + name);
  const fs::path config_file = dir / "backend_only.yaml";
  std::ofstream(config_file) << "dataset:\n  type: g2o_graph\n  path: " << file.string()
                             << "\nplugins:\n"
                                "  - {type: graph_odometry, name: chain, sensors: [graph]}\n"
                                "  - {type: graph_edges, name: edges, sensors: [graph]}\n"
                                "mapper:\n  dimension: "
                             << dimension
                             << "\n  anchor: {mode: constant}\n  optimize_on_commit: false\n"
                                "backend: {mode: batch}\nclock: {as_fast_as_possible: true}\n"
                                "output: {dir: "
                             << (dir / "out").string() << "}\nlogging: {level: warn}\n";
  auto config = io::loadConfig(config_file);
  ASSERT_TRUE(config.ok()) << config.error();
  core::PluginRegistry registry;
  ASSERT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  auto summary = runner::runMapping(*config, registry);
  ASSERT_TRUE(summary.ok()) << summary.error();
  ASSERT_TRUE(summary->status.ok()) << summary->status.message();
  std::size_t edges = 0;
  const double reference = optimizeChi2(file, &edges);
  EXPECT_EQ(summary->factors, edges) << "every edge, no null-motion factor";
  EXPECT_EQ(summary->factors_by_plugin.count("null_motion"), 0u);
  EXPECT_NEAR(summary->final_chi2, reference, 1e-6 * reference)
      << name << ": run " << summary->final_chi2 << " vs optimize " << reference;
  ::testing::Test::RecordProperty("run_chi2", std::to_string(summary->final_chi2));
  ::testing::Test::RecordProperty("optimize_chi2", std::to_string(reference));
}

TEST(G2oGraphDatasetTest, Intel2d) { expectSameChi2("intel.g2o", 2); }
TEST(G2oGraphDatasetTest, SmallGrid3d) { expectSameChi2("smallGrid3D.g2o", 3); }
TEST(G2oGraphDatasetTest, Sphere2500) { expectSameChi2("sphere2500.g2o", 3); }

}  // namespace
}  // namespace omnimapper
