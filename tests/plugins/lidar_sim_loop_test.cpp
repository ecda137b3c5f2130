// The simulated 3D-lidar loop end to end (issue 10, label `slow`): the
// campus world's 500 m loop simulated here with every VLP-16 scan, then
// configs/sim_pcd_lidar.yaml run on it with and without its icp_3d loop
// closure. Loop closure must lower the ATE and the map must be written.
// Odometry alone must drift less than the 1 % (KITTI segments): it
// drifted 1.03 % with point-to-point ICP and 0.55 % with the point-to-plane
// default (docs/benchmarks.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/sim/simulator.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  double drift_percent = 0.0;
  double ate_m = 0.0;
  std::size_t loops = 0;
  fs::path out;
};

Outcome runOn(const fs::path& pcd, const fs::path& out, bool loops) {
  auto config = io::loadConfig(fs::path(OMNIMAPPER_SOURCE_DIR) / "configs/sim_pcd_lidar.yaml");
  EXPECT_TRUE(config.ok()) << config.error();
  config->dataset.path = pcd;
  config->output.dir = out;
  config->logging.level = "warn";
  if (!loops) {
    auto& p = config->plugins;
    p.erase(std::remove_if(p.begin(), p.end(),
                           [](const io::PluginConfig& c) { return c.type == "icp_3d"; }),
            p.end());
  }
  core::PluginRegistry registry;
  EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  auto summary = runner::runMapping(*config, registry);
  EXPECT_TRUE(summary.ok()) << summary.error();
  EXPECT_TRUE(summary->status.ok()) << summary->status.message();
  auto gt = io::readTrajectory(pcd / "ground_truth.tum");
  auto est = io::readTrajectory(out / "trajectory.tum");
  EXPECT_TRUE(gt.ok() && est.ok());
  auto result = eval::evaluate(*gt, *est);
  EXPECT_TRUE(result.ok()) << result.error();
  Outcome o;
  o.drift_percent = result->drift.translation_percent;
  o.ate_m = result->ape.translation.rmse;
  o.loops = summary->loop_closures;
  o.out = out;
  return o;
}

TEST(LidarSimLoop, OdometryDriftIsLowAndLoopsLowerTheAte) {
  const fs::path dir = fs::temp_directory_path() / "omnimapper_lidar_sim_loop_test";
  fs::remove_all(dir);
  sim::SimConfig sc;
  sc.world = "campus";
  sc.sensors = {"lidar3d", "odometry"};
  sc.seed = 1;
  sc.lidar3d.max_scans = 0;  // every scan at 10 Hz
  auto sim = sim::simulate(sc, dir / "sim");
  ASSERT_TRUE(sim.ok()) << sim.error();

  const Outcome odometry = runOn(dir / "sim/pcd", dir / "odometry", false);
  const Outcome slam = runOn(dir / "sim/pcd", dir / "slam", true);
  std::printf("odometry: drift %.3f %%, ATE %.3f m; with loops (%zu): drift %.3f %%, ATE %.3f m\n",
              odometry.drift_percent, odometry.ate_m, slam.loops, slam.drift_percent, slam.ate_m);
  EXPECT_LT(odometry.drift_percent, 1.0);
  EXPECT_EQ(odometry.loops, 0u);
  EXPECT_GE(slam.loops, 1u);
  EXPECT_LT(slam.ate_m, odometry.ate_m);
  EXPECT_TRUE(fs::exists(slam.out / "map.pcd"));
  EXPECT_TRUE(fs::exists(slam.out / "map.ply"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace omnimapper
