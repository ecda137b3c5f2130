// Issue 11 on the real frames in ../shared/data (skipped without the data):
//  - 7-Scenes RedKitchen loop frames (250/260/270 and, 700 frames later,
//    950/960/970) as one dataset with configs/7scenes_loop_frames.yaml: rgbd_odometry
//    loses tracking across the 22.7 s gap; the loop-closure stage joins the
//    two groups again and the ATE against the reference poses is < 0.03 m.
//    Without loop closure the second group is not connected to the first and
//    the run summary says so.
//  - ICL-NUIM livingroom1 frames 0-59 with configs/icl_rgbd.yaml and 7-Scenes
//    0-59: trajectory.tum, ground_truth.tum, mesh.ply and map.ply are written;
//    the ICL mesh has >= 10k vertices.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/seven_scenes_reader.h"
#include "omnimapper/runner/run_mapping.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Run {
  runner::RunSummary summary;
  fs::path dir;
};

std::optional<Run> runConfig(const std::string& config_name, const fs::path& data,
                             const std::string& tag, bool loop_closure) {
  const fs::path dir = testing::scratchDir("rgbd_mapping_" + tag);
  auto config =
      io::loadConfig(fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / (config_name + ".yaml"));
  EXPECT_TRUE(config.ok()) << config.error();
  if (!config.ok()) return std::nullopt;
  config->dataset.path = data;
  config->output.dir = dir;
  config->logging.level = "warn";
  for (auto& p : config->plugins) {
    if (p.type == "rgbd_odometry") p.params.set("loop_closure", loop_closure);
  }
  core::PluginRegistry registry;
  EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  auto summary = runner::runMapping(*config, registry);
  EXPECT_TRUE(summary.ok()) << summary.error();
  if (!summary.ok()) return std::nullopt;
  EXPECT_TRUE(summary->status.ok()) << summary->status.message();
  return Run{*summary, dir};
}

double ateOf(const fs::path& dir, const core::Trajectory& gt, std::size_t* matched) {
  auto est = io::readTrajectory(dir / "trajectory.tum");
  EXPECT_TRUE(est.ok()) << est.error();
  if (!est.ok()) return 1e9;
  auto result = eval::evaluate(gt, *est);
  EXPECT_TRUE(result.ok()) << result.error();
  if (!result.ok()) return 1e9;
  *matched = result->matched.gt.size();
  return result->ape.translation.rmse;
}

// "element vertex N" of a PLY header.
std::size_t plyVertices(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  for (std::string line; std::getline(in, line) && line != "end_header";) {
    if (line.rfind("element vertex ", 0) == 0) return std::stoul(line.substr(15));
  }
  return 0;
}

core::Trajectory loopFramesTruth(const fs::path& data) {
  plugins::RgbdFolderParams p;
  p.folder = data;
  auto reader = plugins::openSevenScenes(p);
  EXPECT_TRUE(reader.ok()) << reader.error();
  if (!reader.ok()) return {};
  EXPECT_EQ((*reader)->numElements(), 6u);
  // Stamped at 30 Hz from the frame number: frame 950 is 22.67 s after 270.
  const auto& frames = (*reader)->frames();
  EXPECT_NEAR(core::secondsBetween(frames[2].stamp, frames[3].stamp), 680.0 / 30.0, 1e-6);
  return (*reader)->groundTruth().value_or(core::Trajectory());
}

TEST(RgbdMappingRealData, SevenScenesLoopFramesAreJoinedByALoopClosure) {
  const fs::path data = testing::dataPath("rgbd/7scenes_redkitchen_loop_frames");
  if (!fs::exists(data)) GTEST_SKIP() << "no " << data.string();
  const core::Trajectory gt = loopFramesTruth(data);
  ASSERT_EQ(gt.size(), 6u);
  auto run = runConfig("7scenes_loop_frames", data, "loop_on", true);
  ASSERT_TRUE(run);
  EXPECT_GE(run->summary.loop_closures, 1u);
  EXPECT_EQ(run->summary.poses_unconnected, 0u);
  EXPECT_EQ(run->summary.poses, 6u);
  std::size_t matched = 0;
  const double ate = ateOf(run->dir, gt, &matched);
  EXPECT_EQ(matched, 6u);
  std::cout << "loop frames with loop closure: " << run->summary.loop_closures
            << " loops, ATE RMSE " << ate << " m\n";
  EXPECT_LT(ate, 0.03);
  EXPECT_THAT(runner::formatSummary(run->summary), ::testing::Not(HasSubstr("tracking lost")));
  for (const char* f : {"trajectory.tum", "ground_truth.tum", "mesh.ply", "map.ply"}) {
    EXPECT_TRUE(fs::exists(run->dir / f)) << f;
  }
}

TEST(RgbdMappingRealData, SevenScenesLoopFramesWithoutLoopClosureLoseTheSecondGroup) {
  const fs::path data = testing::dataPath("rgbd/7scenes_redkitchen_loop_frames");
  if (!fs::exists(data)) GTEST_SKIP() << "no " << data.string();
  const core::Trajectory gt = loopFramesTruth(data);
  auto run = runConfig("7scenes_loop_frames", data, "loop_off", false);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->summary.loop_closures, 0u);
  EXPECT_EQ(run->summary.poses_unconnected, 3u);  // 950, 960, 970
  const std::string text = runner::formatSummary(run->summary);
  std::cout << text;
  EXPECT_THAT(text, HasSubstr("tracking lost:"));
  EXPECT_THAT(text, HasSubstr("3 of 6 poses not connected to the first pose"));
  std::size_t matched = 0;
  const double ate = ateOf(run->dir, gt, &matched);
  std::cout << "loop frames without loop closure: ATE RMSE " << ate << " m\n";
  EXPECT_GT(ate, 0.03);  // the second group sits where the null-motion guess left it
}

TEST(RgbdMappingRealData, IclWritesTrajectoryGroundTruthAndAMeshOfAtLeast10kVertices) {
  const fs::path data = testing::dataPath("rgbd/icl_livingroom1_micro");
  if (!fs::exists(data)) GTEST_SKIP() << "no " << data.string();
  auto run = runConfig("icl_rgbd", data, "icl", true);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->summary.poses_unconnected, 0u);
  for (const char* f : {"trajectory.tum", "ground_truth.tum", "mesh.ply", "map.ply"}) {
    EXPECT_TRUE(fs::exists(run->dir / f)) << f;
  }
  const std::size_t vertices = plyVertices(run->dir / "mesh.ply");
  std::cout << "ICL mesh: " << vertices << " vertices; map: " << plyVertices(run->dir / "map.ply")
            << " points\n";
  EXPECT_GE(vertices, 10000u);
  // Both the mesh and the cloud map carry the colour images' colours.
  for (const char* f : {"mesh.ply", "map.ply"}) {
    std::ifstream in(run->dir / f, std::ios::binary);
    std::string header, line;
    while (std::getline(in, line) && line != "end_header") header += line + "\n";
    EXPECT_THAT(header, HasSubstr("property uchar red")) << f;
  }
  ASSERT_TRUE(run->summary.ground_truth.has_value());
  EXPECT_LT(run->summary.ground_truth->ate_rmse_m, 0.01);
}

TEST(RgbdMappingRealData, SevenScenes0To59WritesEveryOutput) {
  const fs::path data = testing::dataPath("rgbd/7scenes_redkitchen_0_59");
  if (!fs::exists(data)) GTEST_SKIP() << "no " << data.string();
  auto run = runConfig("7scenes_rgbd", data, "7scenes", true);
  ASSERT_TRUE(run);
  for (const char* f : {"trajectory.tum", "ground_truth.tum", "mesh.ply", "map.ply"}) {
    EXPECT_TRUE(fs::exists(run->dir / f)) << f;
  }
  EXPECT_GT(plyVertices(run->dir / "mesh.ply"), 10000u);
  ASSERT_TRUE(run->summary.ground_truth.has_value());
  EXPECT_LT(run->summary.ground_truth->ate_rmse_m, 0.03);
}

}  // namespace
}  // namespace omnimapper
