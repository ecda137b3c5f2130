// sim::simulateFromGroundTruth: GNSS fixes at the requested rate on the
// ground truth's own stamps with the requested noise, odometry whose
// increments follow the ground truth, determinism per seed, and the errors.
#include "omnimapper/sim/from_ground_truth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omnimapper/io/trajectory_file.h"
#include "text_file_util.h"

namespace omnimapper::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// 60 s at 40 Hz on a circle of radius 10 m (TUM: t x y z qx qy qz qw).
// Names carry the process id: ctest runs these tests in parallel processes, and
// other checkouts' runs share the temp folder.
fs::path tempPath(const std::string& stem, const std::string& extension = "") {
  return fs::temp_directory_path() / (stem + "_" + std::to_string(::getpid()) + extension);
}

fs::path writeTum() {
  const fs::path p = tempPath("from_gt_test", ".tum");
  std::ofstream out(p);
  out.precision(12);
  for (int k = 0; k <= 2400; ++k) {
    const double t = 100.0 + k * 0.025, a = 0.05 * (t - 100.0);
    out << t << " " << 10 * std::cos(a) << " " << 10 * std::sin(a) << " 1.5 0 0 " << std::sin(a / 2)
        << " " << std::cos(a / 2) << "\n";
  }
  return p;
}

std::vector<std::vector<double>> readCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

using omnimapper::testing::slurp;

TEST(FromGroundTruthTest, GnssAtRateWithNoiseAndOdometryIncrements) {
  FromGroundTruthOptions o;
  o.ground_truth = writeTum();
  o.sensors = {"gnss", "odometry"};
  o.seed = 7;
  const fs::path dir = tempPath("from_gt_test_out");
  fs::remove_all(dir);
  auto r = simulateFromGroundTruth(o, dir);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->gnss_fixes, 61u);  // 0, 1, ..., 60 s
  EXPECT_EQ(r->odometry_samples, 2401u);
  auto gt = io::readTrajectory(dir / "ground_truth.tum");
  ASSERT_TRUE(gt.ok()) << gt.error();
  const auto gnss = readCsv(dir / "gnss.csv");
  ASSERT_EQ(gnss.size(), 61u);
  double sum2 = 0.0;
  for (std::size_t k = 0; k < gnss.size(); ++k) {
    const core::Timestamp t(static_cast<std::int64_t>(gnss[k][0]));
    auto i = gt->find(t);
    ASSERT_TRUE(i.has_value()) << "fix " << k << " is not at a ground-truth stamp";
    EXPECT_NEAR(core::secondsBetween(gt->startTime(), t), static_cast<double>(k), 1e-6);
    const Eigen::Vector3d e =
        Eigen::Vector3d(gnss[k][1], gnss[k][2], gnss[k][3]) - gt->pose(*i).translation();
    sum2 += e.squaredNorm();
    EXPECT_DOUBLE_EQ(gnss[k][4], 0.5);
  }
  const double rms_axis = std::sqrt(sum2 / (3.0 * gnss.size()));
  EXPECT_GT(rms_axis, 0.35);
  EXPECT_LT(rms_axis, 0.65);
  // Odometry: starts at identity; its path length follows the ground truth's.
  const auto odo = readCsv(dir / "odometry.csv");
  ASSERT_EQ(odo.size(), 2401u);
  EXPECT_NEAR(odo[0][1], 0.0, 1e-12);
  const Eigen::Vector3d last(odo.back()[1], odo.back()[2], odo.back()[3]);
  const core::Pose3 rel = gt->pose(0).inverse() * gt->pose(gt->size() - 1);
  EXPECT_LT((last - rel.translation()).norm(), 1.0);   // a few dm of drift over 30 m
  EXPECT_GT((last - rel.translation()).norm(), 1e-4);  // but noisy

  // Same seed: same files; another seed: other noise.
  const std::string first = slurp(dir / "gnss.csv");
  ASSERT_TRUE(simulateFromGroundTruth(o, dir).ok());
  EXPECT_EQ(slurp(dir / "gnss.csv"), first);
  o.seed = 8;
  ASSERT_TRUE(simulateFromGroundTruth(o, dir).ok());
  EXPECT_NE(slurp(dir / "gnss.csv"), first);
}

TEST(FromGroundTruthTest, DurationAndErrors) {
  FromGroundTruthOptions o;
  o.ground_truth = writeTum();
  o.sensors = {"gnss"};
  o.duration_s = 10.0;
  o.gnss_rate_hz = 2.0;
  const fs::path dir = tempPath("from_gt_test_out2");
  auto r = simulateFromGroundTruth(o, dir);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->gnss_fixes, 21u);
  EXPECT_FALSE(fs::exists(dir / "odometry.csv") && r->odometry_samples > 0);

  o.sensors = {"gps"};
  auto bad = simulateFromGroundTruth(o, dir);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.error(), HasSubstr("unknown sensor 'gps'"));
  o.sensors = {};
  EXPECT_FALSE(simulateFromGroundTruth(o, dir).ok());
  o.sensors = {"gnss"};
  o.ground_truth = "/nonexistent/gt.tum";
  EXPECT_FALSE(simulateFromGroundTruth(o, dir).ok());
  o.ground_truth = writeTum();
  o.gnss_rate_hz = 0.0;
  EXPECT_THAT(simulateFromGroundTruth(o, dir).error(), HasSubstr("--gnss-rate"));
}

}  // namespace
}  // namespace omnimapper::sim
