// `omnimapper run` (runner::runMapping) with configs/icl_rgbd.yaml and
// configs/7scenes_rgbd.yaml on the real frames in ../shared/data (issue 11):
// rgbd_odometry's keyframe trajectory against the reader's groundTruth(),
// SE(3)-aligned ATE (translation RMSE). Bars: ICL-NUIM livingroom1 frames
// 0-59 < 0.01 m, 7-Scenes RedKitchen 0-59 < 0.03 m. Each run writes
// trajectory.tum, ground_truth.tum, landmarks.json (with planes) and mesh.ply.
// Skipped without the data.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <iterator>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/redwood_reader.h"
#include "omnimapper/plugins/seven_scenes_reader.h"
#include "omnimapper/runner/run_mapping.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;

// Runs `config_name` on `data`, returns the ATE RMSE (m) against `gt`.
double runAndEvaluate(const std::string& config_name, const fs::path& data,
                      const core::Trajectory& gt) {
  const fs::path dir = testing::scratchDir("rgbd_real_" + config_name);
  auto config =
      io::loadConfig(fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / (config_name + ".yaml"));
  EXPECT_TRUE(config.ok()) << config.error();
  if (!config.ok()) return 1e9;
  config->dataset.path = data;
  config->output.dir = dir;
  config->logging.level = "warn";
  core::PluginRegistry registry;
  EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  auto summary = runner::runMapping(*config, registry);
  EXPECT_TRUE(summary.ok()) << summary.error();
  if (!summary.ok()) return 1e9;
  EXPECT_TRUE(summary->status.ok()) << summary->status.message();
  for (const char* file : {"trajectory.tum", "ground_truth.tum", "landmarks.json", "mesh.ply"}) {
    EXPECT_TRUE(fs::exists(dir / file)) << config_name << " wrote no " << file;
  }
  if (fs::exists(dir / "landmarks.json")) {
    std::ifstream in(dir / "landmarks.json");
    const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(json.find("\"normal\""), std::string::npos) << config_name << ": no plane landmark";
  }
  auto est = io::readTrajectory(dir / "trajectory.tum");
  EXPECT_TRUE(est.ok()) << est.error();
  if (!est.ok()) return 1e9;
  // Keyframes only: at least one every ~0.03 m / 2 deg of the 0.3-1 m paths.
  EXPECT_GE(est->size(), 8u);
  auto result = eval::evaluate(gt, *est);
  EXPECT_TRUE(result.ok()) << result.error();
  if (!result.ok()) return 1e9;
  EXPECT_EQ(result->matched.gt.size(), est->size()) << "every keyframe has a reference pose";
  std::cout << config_name << ": " << est->size() << " keyframes, ATE RMSE "
            << result->ape.translation.rmse << " m, RPE RMSE " << result->rpe.translation.rmse
            << " m / " << result->rpe.rotation_deg.rmse << " deg\n";
  return result->ape.translation.rmse;
}

TEST(RgbdOdometryRealData, IclLivingroom1Frames0To59AteBelow1cm) {
  const fs::path data = testing::dataPath("rgbd/icl_livingroom1_micro");
  if (!fs::exists(data)) GTEST_SKIP() << "no " << data.string();
  plugins::RgbdFolderParams p;
  p.folder = data;
  auto reader = plugins::openRedwood(p, "livingroom1-traj.txt");
  ASSERT_TRUE(reader.ok()) << reader.error();
  ASSERT_EQ((*reader)->numElements(), 60u);
  auto gt = (*reader)->groundTruth();
  ASSERT_TRUE(gt.has_value());
  ASSERT_EQ(gt->size(), 60u);
  // The reference path of frames 0-59 is 1.05 m long (SOURCE.txt).
  EXPECT_NEAR(gt->length(), 1.05, 0.01);
  EXPECT_LT(runAndEvaluate("icl_rgbd", data, *gt), 0.01);
}

TEST(RgbdOdometryRealData, SevenScenesRedKitchen0To59AteBelow3cm) {
  const fs::path data = testing::dataPath("rgbd/7scenes_redkitchen_0_59");
  if (!fs::exists(data)) GTEST_SKIP() << "no " << data.string();
  plugins::RgbdFolderParams p;
  p.folder = data;
  auto reader = plugins::openSevenScenes(p);
  ASSERT_TRUE(reader.ok()) << reader.error();
  ASSERT_EQ((*reader)->numElements(), 60u);
  EXPECT_DOUBLE_EQ((*reader)->intrinsics().fx, 585.0);  // camera-intrinsics.txt
  auto gt = (*reader)->groundTruth();
  ASSERT_TRUE(gt.has_value());
  ASSERT_EQ(gt->size(), 60u);
  EXPECT_NEAR(gt->length(), 0.317, 0.005);
  EXPECT_LT(runAndEvaluate("7scenes_rgbd", data, *gt), 0.03);
}

}  // namespace
}  // namespace omnimapper
