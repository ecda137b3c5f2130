// End to end: `omnimapper run` on a 2D odometry + GPS dataset generated here
// with ground truth (drifting, noisy 10 Hz odometry; GPS at 1 Hz with
// sigma 0.5 m). The fused trajectory's RMS position error must be below the
// GPS noise and below the error of the same odometry alone. Also: Ctrl-C
// (SIGINT) during a paced run finishes cleanly with the outputs written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_test_util.h"
#include "odometry_gps_dataset.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/io/trajectory_file.h"
#include "test_data.h"

extern char** environ;

namespace omnimapper {
namespace {

using ::testing::HasSubstr;

using omnimapper::testing::runOmnimapper;
using omnimapper::testing::slurp;

// RMS of the planar position error of `path`'s poses against the truth at their stamps.
double rmsError(const std::filesystem::path& path,
                const std::map<core::Timestamp, core::Pose2>& truth, std::size_t* count) {
  auto traj = io::readTrajectory(path);
  EXPECT_TRUE(traj.ok()) << traj.error();
  if (!traj.ok() || traj->empty()) return 1e9;
  double sum = 0.0;
  for (const auto& p : *traj) {
    const auto it = truth.find(p.stamp);
    EXPECT_NE(it, truth.end()) << "no truth at " << p.stamp.toString();
    if (it == truth.end()) return 1e9;
    sum += (p.pose.translation().head<2>() - it->second.translation()).squaredNorm();
  }
  *count = traj->size();
  return std::sqrt(sum / static_cast<double>(traj->size()));
}

struct E2E : ::testing::Test {
  void SetUp() override {
    // One folder per test: ctest may run them in parallel.
    dir = testing::scratchDir(std::string("run_e2e_") +
                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    data = testing::writeOdometryGpsDataset(dir / "data");
  }
  std::filesystem::path writeConfig(const std::string& name, bool gps, const std::string& extra) {
    const auto path = dir / (name + ".yaml");
    std::ofstream(path) << testing::odometryGpsConfig(dir / "data", dir / ("out_" + name), gps,
                                                      data.start, extra);
    return path;
  }
  std::filesystem::path dir;
  testing::OdometryGpsDataset data;
};

TEST_F(E2E, FusedTrajectoryBeatsGpsNoiseAndOdometryAlone) {
  const auto fast = "clock: {as_fast_as_possible: true}\n";
  const auto gps_config = writeConfig("gps", true, fast);
  const auto odom_config = writeConfig("odom", false, fast);

  ASSERT_EQ(runOmnimapper({"run", gps_config.string()}, dir / "gps.log"), 0)
      << slurp(dir / "gps.log");
  ASSERT_EQ(runOmnimapper({"run", odom_config.string()}, dir / "odom.log"), 0)
      << slurp(dir / "odom.log");

  std::size_t n_gps = 0, n_odom = 0;
  const double rms_gps = rmsError(dir / "out_gps" / "trajectory.tum", data.truth, &n_gps);
  const double rms_odom = rmsError(dir / "out_odom" / "trajectory.tum", data.truth, &n_odom);
  // The raw fixes, for scale (their RMS is about sqrt(2) * 0.5 m).
  double raw = 0.0;
  std::size_t n_raw = 0;
  {
    std::ifstream in(dir / "data" / "gps.csv");
    std::string line;
    std::getline(in, line);
    double t, x, y;
    char c1, c2;
    while (in >> t >> c1 >> x >> c2 >> y) {
      const core::Pose2& p = data.truth.at(core::Timestamp::fromSeconds(t));
      raw += (Eigen::Vector2d(x, y) - p.translation()).squaredNorm();
      ++n_raw;
    }
    raw = std::sqrt(raw / static_cast<double>(n_raw));
  }
  std::cout << "[e2e] RMS position error: odometry+GPS " << rms_gps << " m over " << n_gps
            << " poses; odometry only " << rms_odom << " m over " << n_odom
            << " poses; raw GPS fixes " << raw << " m (sigma 0.5 m per axis)\n";
  RecordProperty("rms_gps_m", std::to_string(rms_gps));
  RecordProperty("rms_odometry_only_m", std::to_string(rms_odom));
  RecordProperty("rms_raw_gps_m", std::to_string(raw));

  EXPECT_EQ(n_gps, data.gps_fixes);
  EXPECT_EQ(n_odom, data.gps_fixes);  // keyframes every second: the same stamps
  EXPECT_LT(rms_gps, 0.5);
  EXPECT_LT(rms_gps, rms_odom);
  EXPECT_LT(rms_gps, raw);  // the fusion is better than the fixes alone

  // The summary and the other outputs.
  const std::string log = slurp(dir / "gps.log");
  for (const char* line : {"run summary", "status:            ok", "poses:             121",
                           "gps 121", "odom 120", "peak memory:", "VmHWM"}) {
    EXPECT_THAT(log, HasSubstr(line));
  }
  auto g2o = io::readGraphFile(dir / "out_gps" / "graph.g2o");
  ASSERT_TRUE(g2o.ok()) << g2o.error();
  EXPECT_EQ(g2o->edges.size(), 120u);
  EXPECT_TRUE(std::filesystem::exists(dir / "out_gps" / "trajectory.kitti"));
}

TEST_F(E2E, CommandLineOverridesWindowAndOutput) {
  const auto config = writeConfig("window", true, "clock: {as_fast_as_possible: true}\n");
  const auto out = dir / "elsewhere";
  ASSERT_EQ(runOmnimapper({"run", config.string(), "--output", out.string(), "--start", "10",
                           "--end", "20.5", "--dataset", (dir / "data").string()},
                          dir / "window.log"),
            0)
      << slurp(dir / "window.log");
  auto traj = io::readTrajectory(out / "trajectory.tum");
  ASSERT_TRUE(traj.ok()) << traj.error();
  EXPECT_EQ(traj->size(), 11u);  // fixes at 10, 11, ..., 20
  EXPECT_EQ(traj->startTime(), core::Timestamp::fromSeconds(10));
  EXPECT_FALSE(std::filesystem::exists(dir / "out_window"));
}

TEST_F(E2E, ConfigErrorsExitNonZeroWithTheMessage) {
  const auto path = dir / "bad.yaml";
  std::ofstream(path) << "dataset:\n  type: csv_log\n  path: " << (dir / "data").string()
                      << "\nmapper:\n  dimention: 2\n";
  EXPECT_EQ(runOmnimapper({"run", path.string()}, dir / "bad.log"), 1);
  EXPECT_THAT(
      slurp(dir / "bad.log"),
      HasSubstr(path.string() + ":5:3: mapper.dimention: unknown key; did you mean 'dimension'?"));
}

TEST_F(E2E, SigintFinishesCleanlyAndSavesEverything) {
  // Paced at 4x real time, the 120 s dataset would take 30 s; interrupt it early.
  const auto config = writeConfig("sigint", true, "clock: {rate: 4.0}\n");
  const auto log = dir / "sigint.log";
  // Once it runs, it plays ~1 s (4 s of data) before the SIGINT.
  const omnimapper::testing::SignalledRun r = omnimapper::testing::runThenSignal(
      config, log, SIGINT, std::chrono::seconds(20), std::chrono::seconds(20));
  ASSERT_TRUE(r.stopped()) << "SIGINT: " << r.problem() << "\n" << slurp(log);
  const int status = r.status;
  const double stop_s = r.stop_s;
  ASSERT_TRUE(WIFEXITED(status)) << slurp(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(log);
  EXPECT_LT(stop_s, 5.0);
  EXPECT_THAT(slurp(log), HasSubstr("interrupted"));
  auto traj = io::readTrajectory(dir / "out_sigint" / "trajectory.tum");
  ASSERT_TRUE(traj.ok()) << traj.error();
  EXPECT_GE(traj->size(), 2u);
  EXPECT_LT(traj->size(), 40u);
  EXPECT_TRUE(std::filesystem::exists(dir / "out_sigint" / "graph.g2o"));
}

}  // namespace
}  // namespace omnimapper
