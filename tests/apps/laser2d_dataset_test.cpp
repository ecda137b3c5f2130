// Issue 5 end to end on the real Radish "corrected" logs (Intel Research Lab,
// MIT CSAIL): perturb the odometry (`omnimapper perturb-odometry`), map the
// perturbed log with configs/laser_2d.yaml (odometry + point-to-line scan
// matching + loop closure), and evaluate against the original log's laser
// poses, the reference (`omnimapper eval LOG est.tum`). Runs the real binary.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "test_data.h"

#include "cli_test_util.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using testing::runOmnimapper;
using testing::slurp;

double evaluate(const fs::path& reference, const fs::path& estimate, const fs::path& log) {
  const int rc = runOmnimapper(
      {"eval", "--json", "--order", "reorder", reference.string(), estimate.string()}, log);
  EXPECT_EQ(rc, 0) << slurp(log);
  return testing::apeRmseOfEvalJson(slurp(log));
}

void mapLog(const std::string& name) {
  const fs::path reference =
      testing::dataPath("laser2d/radish_corrected/" + name + "-corrected.log.gz");
  if (!fs::exists(reference)) GTEST_SKIP() << reference << " not found (OMNIMAPPER_DATA)";
  const fs::path dir = testing::scratchDir("laser2d_" + name);
  const fs::path perturbed = dir / (name + "-perturbed.log");
  ASSERT_EQ(runOmnimapper({"perturb-odometry", reference.string(), "-o", perturbed.string(),
                           "--seed", "1"},
                          dir / "perturb.txt"),
            0)
      << slurp(dir / "perturb.txt");
  const double odometry_ate = evaluate(reference, perturbed, dir / "eval_odometry.json");

  const fs::path out = dir / "map";
  const fs::path config = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "laser_2d.yaml";
  ASSERT_EQ(runOmnimapper({"run", config.string(), "--dataset", perturbed.string(), "--output",
                           out.string()},
                          dir / "run.txt"),
            0)
      << slurp(dir / "run.txt");
  const double slam_ate = evaluate(reference, out / "trajectory.tum", dir / "eval_slam.json");
  std::cout << name << ": ATE RMSE odometry only " << odometry_ate << " m, laser SLAM "
            << slam_ate << " m\n";
  EXPECT_GE(odometry_ate, 1.0) << "the perturbation should make odometry alone poor";
  EXPECT_GT(slam_ate, 0.0);
  EXPECT_LT(slam_ate, 0.10) << slurp(dir / "run.txt");
  // The occupancy grid is written (PGM + PNG + map_server YAML).
  EXPECT_TRUE(fs::exists(out / "map.pgm"));
  EXPECT_TRUE(fs::exists(out / "map.png"));
  EXPECT_TRUE(fs::exists(out / "map.yaml"));
  const std::string summary = slurp(dir / "run.txt");
  EXPECT_NE(summary.find("loop closures:"), std::string::npos) << summary;
}

TEST(Laser2dDataset, IntelPerturbedOdometryMapsBelowTenCentimetres) { mapLog("intel"); }
TEST(Laser2dDataset, CsailPerturbedOdometryMapsBelowTenCentimetres) { mapLog("csail"); }

}  // namespace
}  // namespace omnimapper
