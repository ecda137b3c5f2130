// `omnimapper register --method gicp --voxel 0.2` on the shared real lidar
// pair (fast_gicp's 251371071.pcd onto 251370668.pcd; its relative.txt is
// T_target_source): within 0.05 m / 1 deg of the reference from seeded
// initial errors of 0.5 m and 10 deg in random directions.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <random>

#include "cli_test_util.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix4d readMatrix(const fs::path& path) {
  std::ifstream in(path);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  EXPECT_TRUE(in) << path;
  return m;
}

std::string initArg(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.12f,%.12f,%.12f,%.12f,%.12f,%.12f", T.translation().x(),
                T.translation().y(), T.translation().z(), roll, pitch, yaw);
  return buf;
}

TEST(RegisterDatasetTest, LidarPairGicpWithinReferenceFromLargeInitialErrors) {
  const fs::path dir = testing::dataPath("pointclouds/lidar_pair_gicp");
  const fs::path source = dir / "fast_gicp_251371071.pcd";
  const fs::path target = dir / "fast_gicp_251370668.pcd";
  if (!fs::exists(source) || !fs::exists(target)) GTEST_SKIP() << "no lidar pair (OMNIMAPPER_DATA)";
  Eigen::Isometry3d ref(readMatrix(dir / "fast_gicp_relative.txt"));
  const fs::path log = testing::scratchDir("register_dataset") / "out.json";
  std::mt19937 rng(2024);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    // Exactly 0.5 m and 10 deg, in random directions (trial 0: from identity).
    Eigen::Isometry3d init = Eigen::Isometry3d::Identity();
    if (trial > 0) {
      const Eigen::Vector3d dt = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * 0.5;
      const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
      d.linear() = Eigen::AngleAxisd(10.0 * kPi / 180.0, axis).toRotationMatrix();
      d.translation() = dt;
      init = ref * d;
    }
    ASSERT_EQ(testing::runOmnimapper({"register", source.string(), target.string(), "--method",
                                      "gicp", "--voxel", "0.2", "--init", initArg(init), "--json"},
                                     log),
              0)
        << testing::slurp(log);
    const auto j = nlohmann::json::parse(testing::slurp(log));
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) T(r, c) = j["transform"][r][c].get<double>();
    }
    const Eigen::Isometry3d E = ref.inverse() * Eigen::Isometry3d(T);
    const double dt = E.translation().norm();
    const double dr = Eigen::AngleAxisd(E.linear()).angle() * 180.0 / kPi;
    std::cout << "trial " << trial << ": " << dt << " m, " << dr << " deg, " << j["iterations"]
              << " iterations, " << j["time_ms"] << " ms\n";
    EXPECT_LT(dt, 0.05) << "trial " << trial << " init " << initArg(init);
    EXPECT_LT(dr, 1.0) << "trial " << trial << " init " << initArg(init);
    EXPECT_TRUE(j["converged"].get<bool>()) << "trial " << trial;
    EXPECT_GT(j["fitness"].get<double>(), 0.9) << "trial " << trial;
    for (const char* key : {"fitness", "rmse", "iterations", "time_ms"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
  }
}

TEST(RegisterDatasetTest, BadInputIsAClearError) {
  const fs::path dir = testing::dataPath("pointclouds/lidar_pair_gicp");
  const fs::path target = dir / "fast_gicp_251370668.pcd";
  if (!fs::exists(target)) GTEST_SKIP() << "no lidar pair (OMNIMAPPER_DATA)";
  const fs::path scratch = testing::scratchDir("register_bad");
  { std::ofstream(scratch / "odd.bin") << "12345"; }
  const fs::path log = scratch / "out.txt";
  EXPECT_EQ(testing::runOmnimapper({"register", (scratch / "odd.bin").string(), target.string()}, log), 1);
  EXPECT_NE(testing::slurp(log).find("odd.bin: 5 bytes is not a multiple of 16"), std::string::npos)
      << testing::slurp(log);
  { std::ofstream(scratch / "empty.bin"); }
  EXPECT_EQ(testing::runOmnimapper({"register", (scratch / "empty.bin").string(), target.string()}, log), 1);
  EXPECT_NE(testing::slurp(log).find("empty.bin (source): the cloud is empty"), std::string::npos)
      << testing::slurp(log);
  EXPECT_EQ(testing::runOmnimapper({"register", target.string(), target.string(), "--init", "1,2,3"}, log), 1);
  EXPECT_NE(testing::slurp(log).find("--init: expected 6"), std::string::npos) << testing::slurp(log);
}

}  // namespace
}  // namespace omnimapper
