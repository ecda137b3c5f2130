// `omnimapper simulate` end to end: the real binary writes a dataset that the
// other commands take (`run` on csv_log/, `eval` on the CARMEN logs), bad
// arguments fail with a message, and docs/simulator.md lists exactly the
// parameters the program knows (`--list-params`).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omnimapper/io/trajectory_file.h"

#include "cli_test_util.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using testing::runOmnimapper;
using testing::slurp;

using SimulateCli = testing::ScratchDirTest;

TEST_F(SimulateCli, WritesDatasetsTheOtherCommandsRead) {
  const fs::path out = dir_ / "sim";
  ASSERT_EQ(runOmnimapper({"simulate", "--world", "office", "--sensors", "laser2d,odometry,gps",
                           "--duration", "20", "--seed", "4", "-o", out.string()},
                          dir_ / "sim.txt"),
            0)
      << slurp(dir_ / "sim.txt");
  const std::string summary = slurp(dir_ / "sim.txt");
  EXPECT_NE(summary.find("simulated world 'office'"), std::string::npos) << summary;
  EXPECT_NE(summary.find("carmen/sim.log: 1001 ODOM, 201 FLASER"), std::string::npos) << summary;
  EXPECT_NE(summary.find("csv_log/"), std::string::npos) << summary;
  for (const char* f : {"carmen/sim.log", "carmen/ground_truth.log", "carmen/ground_truth.tum",
                        "kaist/sensor_data/gps.csv", "kaist/global_pose.csv",
                        "csv_log/odometry.csv", "csv_log/gps.csv", "landmarks.csv"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // `eval` takes the corrected log as ground truth (no alignment: the odometry
  // starts at the true pose, and 20 s of corridor are too straight for Umeyama).
  ASSERT_EQ(runOmnimapper({"eval", (out / "carmen" / "ground_truth.log").string(),
                           (out / "carmen" / "sim.log").string(), "--align", "none", "--json"},
                          dir_ / "eval.txt"),
            0)
      << slurp(dir_ / "eval.txt");
  // `run` maps the csv_log set with the bundled odometry + GPS configuration;
  // the fused path is closer to the truth than the GPS noise (1.5 m per axis).
  ASSERT_EQ(
      runOmnimapper({"run", OMNIMAPPER_SOURCE_DIR "/configs/odometry_gps_2d.yaml", "--dataset",
                     (out / "csv_log").string(), "--output", (dir_ / "run").string(), "-q"},
                    dir_ / "run.txt"),
      0)
      << slurp(dir_ / "run.txt");
  const auto est = io::readTrajectory(dir_ / "run" / "trajectory.tum");
  const auto gt = io::readTrajectory(out / "csv_log" / "ground_truth.tum");
  ASSERT_TRUE(est.ok()) << est.error();
  ASSERT_TRUE(gt.ok()) << gt.error();
  double sum = 0.0;
  for (const auto& p : *est) {
    const auto i = gt->find(p.stamp);
    ASSERT_TRUE(i) << p.stamp.toString();
    sum += (p.pose.translation() - gt->pose(*i).translation()).head<2>().squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum / est->size()), 1.0);
}

TEST_F(SimulateCli, BadArgumentsFailWithAMessage) {
  EXPECT_EQ(
      runOmnimapper({"simulate", "--world", "moon", "-o", (dir_ / "x").string()}, dir_ / "a.txt"),
      2);
  EXPECT_NE(slurp(dir_ / "a.txt").find("unknown world 'moon'"), std::string::npos);
  EXPECT_EQ(runOmnimapper({"simulate", "--sensors", "sonar", "-o", (dir_ / "x").string()},
                          dir_ / "b.txt"),
            2);
  EXPECT_NE(slurp(dir_ / "b.txt").find("unknown sensor 'sonar'"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(SimulateCli, DocsListEveryParameter) {
  ASSERT_EQ(runOmnimapper({"simulate", "--list-params"}, dir_ / "params.txt"), 0);
  const std::string table = slurp(dir_ / "params.txt");
  EXPECT_GT(table.size(), 1000u);
  const std::string docs = slurp(OMNIMAPPER_SOURCE_DIR "/docs/simulator.md");
  EXPECT_NE(docs.find(table), std::string::npos) << "docs/simulator.md is out of date: paste the "
                                                    "output of `omnimapper simulate --list-params`";
}

}  // namespace
}  // namespace omnimapper
