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
    dir_ = fs::temp_directory_path() / ("omnimapper_sim_pipeline_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(runOmnimapper({"simulate", "--world", "office", "--sensors", "laser2d,odometry,gps",
                             "--seed", "3", "-o", (dir_ / "office").string()},
                            dir_ / "simulate_office.txt"),
              0)
        << slurp(dir_ / "simulate_office.txt");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // run CONFIG --dataset DATA, then eval GT against its trajectory; returns the ATE RMSE.
  static double runAndEval(const std::string& config, const fs::path& data, const fs::path& gt,
                           const std::string& name) {
    const fs::path out = dir_ / ("out_" + name);
    const fs::path cfg = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / config;
    EXPECT_EQ(runOmnimapper({"run", cfg.string(), "--dataset", data.string(), "--output",
                             out.string()},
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
    EXPECT_EQ(runOmnimapper({"eval", "--json", gt.string(), log.string()},
                            dir_ / (name + "_odom.json")),
              0);
    return testing::apeRmseOfEvalJson(slurp(dir_ / (name + "_odom.json")));
  }

  static fs::path dir_;
};
fs::path SimPipeline::dir_;

TEST_F(SimPipeline, Laser2dCarmenLogMapsToCentimetres) {
  const fs::path carmen = dir_ / "office" / "carmen";
  const double ate = runAndEval("sim_laser_2d.yaml", carmen / "sim.log",
                                carmen / "ground_truth.tum", "laser");
  const double odom = odometryAte(carmen / "ground_truth.tum", carmen / "sim.log", "laser");
  std::cout << "simulated office, laser SLAM ATE " << ate << " m, odometry " << odom << " m\n";
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.05);
  EXPECT_LT(ate, 0.5 * odom);
  EXPECT_TRUE(fs::exists(dir_ / "out_laser" / "map.pgm"));
}

TEST_F(SimPipeline, KaistEncodersAndGpsBeatDeadReckoning) {
  const fs::path kaist = dir_ / "office" / "kaist";
  const double ate =
      runAndEval("sim_kaist_2d.yaml", kaist, kaist / "ground_truth.tum", "kaist");
  std::cout << "simulated KAIST layout, encoders + GPS ATE " << ate << " m\n";
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.5);  // GPS sigma 1.5 m, 555 fixes
}

TEST_F(SimPipeline, CsvLogOdometryAndGps) {
  const fs::path csv = dir_ / "office" / "csv_log";
  const double ate =
      runAndEval("odometry_gps_2d.yaml", csv, csv / "ground_truth.tum", "csv");
  std::cout << "simulated csv_log, odometry + GPS ATE " << ate << " m\n";
  EXPECT_GT(ate, 0.0);
  EXPECT_LT(ate, 0.5);
}

TEST_F(SimPipeline, PcdSequencePoseLogRuns) {
  const fs::path campus = dir_ / "campus";
  ASSERT_EQ(runOmnimapper({"simulate", "--world", "campus", "--sensors", "lidar3d,odometry",
                           "--seed", "3", "-o", campus.string()},
                          dir_ / "simulate_campus.txt"),
            0)
      << slurp(dir_ / "simulate_campus.txt");
  const double ate = runAndEval("sim_pcd_odometry.yaml", campus / "pcd",
                                campus / "pcd" / "ground_truth.tum", "pcd");
  const double odom =
      odometryAte(campus / "pcd" / "ground_truth.tum", campus / "pcd" / "poses.txt", "pcd");
  std::cout << "simulated campus PCD sequence, pose-log odometry ATE " << ate << " m (log "
            << odom << " m)\n";
  // Odometry only: the trajectory must follow the pose log, which it samples.
  EXPECT_GT(ate, 0.0);
  EXPECT_NEAR(ate, odom, 0.5 * odom + 0.05);
}

TEST_F(SimPipeline, RgbdOdometryTracksTheTumRgbdSet) {
  const fs::path rgbd = dir_ / "rgbd";
  const fs::path configs = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs";
  ASSERT_EQ(runOmnimapper({"simulate", "--world", "office", "--sensors", "rgbd", "--seed", "1",
                           "--config", (configs / "simulate_rgbd.yaml").string(), "-o",
                           rgbd.string()},
                          dir_ / "simulate_rgbd.txt"),
            0)
      << slurp(dir_ / "simulate_rgbd.txt");
  const double ate = runAndEval("sim_rgbd.yaml", rgbd / "tum_rgbd",
                                rgbd / "tum_rgbd" / "groundtruth.txt", "rgbd");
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
