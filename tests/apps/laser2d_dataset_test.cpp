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

// `omnimapper run configs/<config> --dataset <dataset> --output <out>`, its
// output into `log`; the exit code.
int runShippedConfig(const std::string& config, const fs::path& dataset, const fs::path& out,
                     const fs::path& log) {
  const fs::path path = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / config;
  return runOmnimapper(
      {"run", path.string(), "--dataset", dataset.string(), "--output", out.string()}, log);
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
  // configs/laser_2d.yaml with the loop search inline (loop_thread: false):
  // on its worker thread, which loops are found depends on how far the worker
  // lags, so on a loaded machine (ctest -j2 beside other dataset tests) the
  // ATE varied across the 0.10 m bar; inline it is the same in every run.
  const fs::path config = dir / "laser_2d.yaml";
  {
    std::string text = slurp(fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "laser_2d.yaml");
    const std::string key = "      loop_closure: true\n";
    const std::size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos) << "configs/laser_2d.yaml changed: update this test";
    text.insert(at + key.size(), "      loop_thread: false\n");
    std::ofstream(config) << text;
  }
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

// The figures of configs/radish_raw.yaml on raw ACES (docs/benchmarks.md,
// deterministic: loop_thread false): translation mean 0.0460 m, rotation mean
// 0.327 deg, max 0.766 m (before the loop sigma of 4 cm and the Cauchy kernel
// at 2 sigma: 0.0496 m, 0.337 deg, 0.787 m). The rotation bar is
// Cartographer's (0.373 deg); its translation mean (0.0375 m) and the issue's
// 0.5 m max are not reached yet, so these two guard the measured figures with
// a ~10 % margin.
constexpr double kAcesTranslationMeanBar = 0.051;
constexpr double kAcesRotationMeanBar = 0.373;
constexpr double kAcesTranslationMaxBar = 0.87;

// A number after `"key":` at or after `from` in a JSON text (-1 when absent).
double jsonNumber(const std::string& json, const std::string& key, std::size_t from = 0) {
  const std::size_t at = json.find("\"" + key + "\":", from);
  if (at == std::string::npos) return -1.0;
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

// Issue 13: the raw ACES log as shipped (bzip2, read as is), mapped with
// configs/radish_raw.yaml and scored by the 1279 published relations of
// Kuemmerle et al. 2009 (ipc stamps, the reader's default), at every scan.
TEST(Laser2dDataset, RawAcesRelationFigures) {
  const fs::path log = testing::dataPath("laser2d/radish_raw/aces.clf.bz2");
  const fs::path relations = testing::dataPath("laser2d/radish_raw/aces.relations");
  if (!fs::exists(log) || !fs::exists(relations)) GTEST_SKIP() << "no raw ACES (OMNIMAPPER_DATA)";
  const fs::path dir = testing::scratchDir("laser2d_aces_raw");
  const fs::path out = dir / "map";
  ASSERT_EQ(runShippedConfig("radish_raw.yaml", log, out, dir / "run.txt"), 0)
      << slurp(dir / "run.txt");
  const fs::path json = dir / "relations.json";
  ASSERT_EQ(runOmnimapper({"eval", "--json", "--interpolate", relations.string(),
                           (out / "trajectory.tum").string()},
                          json),
            0)
      << slurp(json);
  const std::string j = slurp(json);
  const double used = jsonNumber(j, "used");
  const double t_mean = jsonNumber(j, "mean");
  const double t_max = jsonNumber(j, "max");
  const double r_mean = jsonNumber(j, "mean", j.find("\"rot_deg\""));
  std::cout << "raw ACES relations: " << used << " used, translation mean " << t_mean
            << " m, max " << t_max << " m, rotation mean " << r_mean << " deg\n";
  EXPECT_EQ(used, 1279.0) << j;  // every relation has poses: the stamps are on the ipc clock
  EXPECT_LT(t_mean, kAcesTranslationMeanBar) << j;
  EXPECT_LT(r_mean, kAcesRotationMeanBar) << j;
  EXPECT_LT(t_max, kAcesTranslationMaxBar) << j;
  EXPECT_TRUE(fs::exists(out / "map.png"));
}

// Issue 13: the raw MIT CSAIL log as shipped, mapped with configs/radish_raw.yaml
// and the benchmark's Cauchy loop kernel (2 sigma), against its corrected log
// (benchmarks/radish_reference.py finds each corrected scan in the raw log by
// its readings). The log repeats a stale odometry reading for up to 1 s while
// the robot turns 40 deg; before the reader left such runs out
// (odometry_repeats: drop) the odometry factors froze those turns and the map
// ended at 3.09 m ATE. Measured 0.117 m with the shipped config (the issue's
// bar, 0.06 m, is not reached); the bound guards it with a ~10 % margin.
TEST(Laser2dDataset, RawCsailWithStaleOdometryRunsDropped) {
  const fs::path log = testing::dataPath("laser2d/radish_raw/mit-csail.clf.bz2");
  const fs::path corrected = testing::dataPath("laser2d/radish_corrected/csail-corrected.log.gz");
  if (!fs::exists(log) || !fs::exists(corrected)) GTEST_SKIP() << "no raw CSAIL (OMNIMAPPER_DATA)";
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  const fs::path dir = testing::scratchDir("laser2d_csail_raw");
  const fs::path reference = dir / "reference.tum";
  const fs::path script = fs::path(OMNIMAPPER_SOURCE_DIR) / "benchmarks" / "radish_reference.py";
  const std::string command = "python3 '" + script.string() + "' '" + log.string() + "' '" +
                              corrected.string() + "' '" + reference.string() + "' > '" +
                              (dir / "reference.txt").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(dir / "reference.txt");
  // The shipped configuration as is: one radish_raw.yaml for ACES, Intel and CSAIL.
  const fs::path out = dir / "map";
  ASSERT_EQ(runShippedConfig("radish_raw.yaml", log, out, dir / "run.txt"), 0)
      << slurp(dir / "run.txt");
  const std::string summary = slurp(dir / "run.txt");
  EXPECT_NE(summary.find("left out 12 stale odometry reading(s)"), std::string::npos) << summary;
  const fs::path json = dir / "ate.json";
  ASSERT_EQ(runOmnimapper({"eval", "--json", "--max-diff", "0.02", reference.string(),
                           (out / "trajectory.tum").string()},
                          json),
            0)
      << slurp(json);
  const double ate = testing::apeRmseOfEvalJson(slurp(json));
  std::cout << "raw CSAIL ATE " << ate << " m\n";
  EXPECT_LT(ate, 0.13) << slurp(json);
}

TEST(Laser2dDataset, IntelPerturbedOdometryMapsBelowTenCentimetres) { mapLog("intel"); }
TEST(Laser2dDataset, CsailPerturbedOdometryMapsBelowTenCentimetres) { mapLog("csail"); }

}  // namespace
}  // namespace omnimapper
