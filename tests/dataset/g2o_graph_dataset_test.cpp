// `omnimapper run` (runner::runMapping) on real pose graphs through the
// g2o_graph pseudo-dataset, batch backend: the final χ² must equal that of
// the `omnimapper optimize` batch path on the same file (1e-6 relative).
// The run initialises each pose by composing the chain edges (the Mapper's
// rule); optimize starts from the file's vertices. Both must reach the same
// minimum for these graphs.
#include <gtest/gtest.h>

#include "g2o_graph_run.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;

void expectSameChi2(const std::string& name, int dimension) {
  const fs::path file = testing::dataPath("posegraph/" + name);
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file.string();
  const fs::path dir = testing::scratchDir("g2o_graph_dataset_" + name);
  auto summary = testing::runConfig(testing::backendOnlyConfig(file, dimension, dir / "out", 1.0),
                                    (dir / "backend_only.yaml").string());
  ASSERT_TRUE(summary.ok() && summary->status.ok());
  auto optimized = testing::optimizeBatch(file);
  ASSERT_TRUE(optimized.ok());
  const double reference = optimized->final_chi2;
  EXPECT_EQ(summary->factors, optimized->edges) << "every edge, no null-motion factor";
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
