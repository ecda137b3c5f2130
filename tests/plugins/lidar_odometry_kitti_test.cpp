// lidar_odometry's pipeline on the 21 real KITTI 00 scans (frames 80-100) of
// ../shared/data/lidar3d: per-frame relative error and the trajectory error
// against the KITTI ground truth (velodyne pose = Tr^-1 GT Tr), with the
// trajectories anchored at the first scan (an upper bound of the
// SE(3)-aligned ATE). Label: dataset.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "omnimapper/plugins/lidar_odometry_pipeline.h"
#include "omnimapper/registration/cloud_io.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d rowMajor3x4(const std::vector<double>& v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = v[4 * r + c];
  }
  return T;
}

std::vector<double> numbers(const std::string& line) {
  std::istringstream in(line);
  std::vector<double> out;
  double x;
  while (in >> x) out.push_back(x);
  return out;
}

struct KittiRun {
  double ate_anchored = 0.0;  ///< RMSE of translation, m
  double ate_aligned = 0.0;   ///< after the best SE(3) alignment (Umeyama, no scale), m
  double rpe_rmse = 0.0;      ///< per-frame relative translation RMSE, m
  double seconds = 0.0;       ///< pipeline time for all scans
};

KittiRun runKitti(const LidarOdometryPipelineOptions& options) {
  const fs::path dir = testing::dataPath("lidar3d/kitti00_velodyne_80_100");
  // calib.txt "Tr:" = T_cam0_velo.
  std::ifstream calib(dir / "calib.txt");
  Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity();
  for (std::string line; std::getline(calib, line);) {
    if (line.rfind("Tr:", 0) == 0) Tr = rowMajor3x4(numbers(line.substr(3)));
  }
  std::ifstream gt_file(testing::dataPath("trajectories/KITTI_00_gt.txt"));
  std::vector<Eigen::Isometry3d> gt;
  int index = 0;
  for (std::string line; std::getline(gt_file, line); ++index) {
    if (index >= 80 && index <= 100) gt.push_back(Tr.inverse() * rowMajor3x4(numbers(line)) * Tr);
  }
  EXPECT_EQ(gt.size(), 21u);
  LidarOdometryPipeline pipeline(options);
  std::vector<Eigen::Isometry3d> est;
  KittiRun run;
  for (int frame = 80; frame <= 100; ++frame) {
    char name[32];
    std::snprintf(name, sizeof(name), "velodyne/%06d.bin", frame);
    auto points = registration::readCloudFile(dir / name);
    EXPECT_TRUE(points.ok()) << points.error();
    if (!points.ok()) return run;
    const auto t0 = std::chrono::steady_clock::now();
    auto step = pipeline.registerScan(*points, core::Timestamp::fromSeconds(0.1 * frame));
    run.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(step.ok()) << step.error();
    if (!step.ok()) return run;
    est.push_back(step->T_odom_lidar);
  }
  double sse = 0.0, rpe = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const Eigen::Isometry3d g = gt.front().inverse() * gt[k];
    sse += (g.translation() - est[k].translation()).squaredNorm();
    if (k > 0) {
      const Eigen::Vector3d dg = (gt[k - 1].inverse() * gt[k]).translation();
      const Eigen::Vector3d de = (est[k - 1].inverse() * est[k]).translation();
      rpe += (dg - de).squaredNorm();
    }
  }
  run.ate_anchored = std::sqrt(sse / est.size());
  Eigen::Matrix3Xd src(3, est.size()), dst(3, est.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    src.col(k) = est[k].translation();
    dst.col(k) = (gt.front().inverse() * gt[k]).translation();
  }
  const Eigen::Matrix4d S = Eigen::umeyama(src, dst, false);
  run.ate_aligned = std::sqrt(
      ((S.topLeftCorner<3, 3>() * src).colwise() + S.topRightCorner<3, 1>() - dst).squaredNorm() /
      est.size());
  run.rpe_rmse = std::sqrt(rpe / (est.size() - 1));
  return run;
}

TEST(LidarOdometryKitti, Frames80To100MeetTheIssueBars) {
  if (!fs::exists(testing::dataPath("lidar3d/kitti00_velodyne_80_100/velodyne/000080.bin"))) {
    GTEST_SKIP() << "no KITTI scans under " << testing::dataDir();
  }
  LidarOdometryPipelineOptions o;  // KISS-ICP's KITTI settings: 100 m, 1 m voxels
  o.max_range = 100.0;
  o.min_range = 5.0;
  if (const char* v = std::getenv("LIDAR_VOXEL")) o.voxel_size = std::atof(v);
  if (const char* v = std::getenv("LIDAR_MIN_RANGE")) o.min_range = std::atof(v);
  if (const char* v = std::getenv("LIDAR_MAX_POINTS")) o.max_points_per_voxel = std::atoi(v);
  const KittiRun plain = runKitti(o);
  o.vertical_angle_correction_deg = 0.205;
  const KittiRun corrected = runKitti(o);
  std::printf(
      "KITTI 00 80-100: ATE aligned %.4f m (anchored %.4f), RPE %.4f m, %.1f ms/scan; "
      "with 0.205 deg correction: %.4f m (%.4f), %.4f m, %.1f ms/scan\n",
      plain.ate_aligned, plain.ate_anchored, plain.rpe_rmse, 1000.0 * plain.seconds / 21,
      corrected.ate_aligned, corrected.ate_anchored, corrected.rpe_rmse,
      1000.0 * corrected.seconds / 21);
  EXPECT_LT(corrected.ate_aligned, 0.05);
  EXPECT_LT(corrected.rpe_rmse, 0.03);
  EXPECT_LT(plain.ate_aligned, 0.10);
}

}  // namespace
}  // namespace omnimapper::plugins
