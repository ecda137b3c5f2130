// Issue 4 end to end: `omnimapper simulate` writes each simulated sensor set,
// `omnimapper run` maps it with the matching config in configs/, and
// `omnimapper eval` scores the result against the simulator's ground truth;
// `omnimapper compare` tables two configs on one simulated dataset. Runs the
// real binary on data the test generates (no shared data needed).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_util.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using testing::runOmnimapper;
using testing::slurp;

class SimPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::freshTempDir("sim_pipeline");
    simulate({"--world", "office", "--sensors", "laser2d,odometry,gps", "--seed", "3"}, "office");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // simulate ARGS -o dir_/NAME, which must succeed.
  static void simulate(std::vector<std::string> args, const std::string& name) {
    args.insert(args.begin(), "simulate");
    args.insert(args.end(), {"-o", (dir_ / name).string()});
    const fs::path log = dir_ / ("simulate_" + name + ".txt");
    ASSERT_EQ(runOmnimapper(args, log), 0) << slurp(log);
  }

  // run CONFIG --dataset DATA, then eval GT against its trajectory; returns the ATE RMSE.
  static double runAndEval(const std::string& config, const fs::path& data, const fs::path& gt,
                           const std::string& name) {
    const fs::path out = dir_ / ("out_" + name);
    const fs::path cfg = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / config;
    EXPECT_EQ(
        runOmnimapper({"run", cfg.string(), "--dataset", data.string(), "--output", out.string()},
                      dir_ / (name + "_run.txt")),
        0)
        << slurp(dir_ / (name + "_run.txt"));
    EXPECT_EQ(runOmnimapper({"eval", "--json", gt.string(), (out / "trajectory.tum").string()},
                            dir_ / (name + "_eval.json")),
              0)
        << slurp(dir_ / (name + "_eval.json"));
    return testing::apeRmseOfEvalJson(slurp(dir_ / (name + "_eval.json")));
  }
  static double odometryAte(const fs::path& gt, const fs::path& log, const std::string& name) {
    EXPECT_EQ(
        runOmnimapper({"eval", "--json", gt.string(), log.string()}, dir_ / (name + "_odom.json")),
        0);
    return testing::apeRmseOfEvalJson(slurp(dir_ / (name + "_odom.json")));
  }

  // The ATE of CONFIG on the simulated office's FOLDER against its ground_truth.tum.
  static double officeAte(const std::string& config, const std::string& folder) {
    const fs::path data = dir_ / "office" / folder;
    const double ate = runAndEval(config, data, data / "ground_truth.tum", folder);
    std::cout << "simulated office " << folder << ", " << config << ": ATE " << ate << " m\n";
    return ate;
  }

  static fs::path dir_;
};
fs::path SimPipeline::dir_;

TEST_F(SimPipeline, Laser2dCarmenLogMapsToCentimetres) {
  const fs::path carmen = dir_ / "office" / "carmen";
  const double ate =
      runAndEval("sim_laser_2d.yaml", carmen / "sim.log", carmen / "ground_truth.tum", "laser");
  const double odom = odometryAte(carmen / "ground_truth.tum", carmen / "sim.log", "laser");
  std::cout << "simulated office, laser SLAM ATE " << ate << " m, odometry " << odom << " m\n";
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.05);
  EXPECT_LT(ate, 0.5 * odom);
  EXPECT_TRUE(fs::exists(dir_ / "out_laser" / "map.pgm"));
}

TEST_F(SimPipeline, KaistEncodersAndGpsBeatDeadReckoning) {
  const double ate = officeAte("sim_kaist_2d.yaml", "kaist");  // encoders + GPS
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.5);  // GPS sigma 1.5 m, 555 fixes
}

TEST_F(SimPipeline, CsvLogOdometryAndGps) {
  const double ate = officeAte("odometry_gps_2d.yaml", "csv_log");
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.5);
}

TEST_F(SimPipeline, PcdSequencePoseLogRuns) {
  const fs::path campus = dir_ / "campus";
  ASSERT_NO_FATAL_FAILURE(
      simulate({"--world", "campus", "--sensors", "lidar3d,odometry", "--seed", "3"}, "campus"));
  const double ate = runAndEval("sim_pcd_odometry.yaml", campus / "pcd",
                                campus / "pcd" / "ground_truth.tum", "pcd");
  const double odom =
      odometryAte(campus / "pcd" / "ground_truth.tum", campus / "pcd" / "poses.txt", "pcd");
  std::cout << "simulated campus PCD sequence, pose-log odometry ATE " << ate << " m (log " << odom
            << " m)\n";
  // Odometry only: the trajectory must follow the pose log, which it samples.
  EXPECT_GT(ate, 0.0);
  EXPECT_NEAR(ate, odom, 0.5 * odom + 0.05);
}

TEST_F(SimPipeline, RgbdOdometryTracksTheTumRgbdSet) {
  const fs::path rgbd = dir_ / "rgbd";
  const fs::path configs = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs";
  ASSERT_NO_FATAL_FAILURE(simulate({"--world", "office", "--sensors", "rgbd", "--seed", "1",
                                    "--config", (configs / "simulate_rgbd.yaml").string()},
                                   "rgbd"));
  const double ate =
      runAndEval("sim_rgbd.yaml", rgbd / "tum_rgbd", rgbd / "tum_rgbd" / "groundtruth.txt", "rgbd");
  std::cout << "simulated TUM RGB-D (30 s, 22.6 m), RGB-D odometry ATE " << ate << " m\n";
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.15);  // measured 0.034 m
}

TEST_F(SimPipeline, CompareTablesTwoConfigsOnOneDataset) {
  const fs::path configs = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs";
  const fs::path out = dir_ / "compare";
  ASSERT_EQ(runOmnimapper({"compare", (configs / "odometry_gps_2d.yaml").string(),
                           (configs / "odometry_2d.yaml").string(), "--dataset",
                           (dir_ / "office" / "csv_log").string(), "-o", out.string()},
                          dir_ / "compare.txt"),
            0)
      << slurp(dir_ / "compare.txt");
  const std::string table = slurp(out / "compare.md");
  EXPECT_NE(table.find("| csv_log | odometry_gps_2d |"), std::string::npos) << table;
  EXPECT_NE(table.find("| csv_log | odometry_2d |"), std::string::npos) << table;
  EXPECT_TRUE(fs::exists(out / "compare.csv"));
  EXPECT_TRUE(fs::exists(out / "csv_log" / "overlay.svg"));
}

}  // namespace
}  // namespace omnimapper
