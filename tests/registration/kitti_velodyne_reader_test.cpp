// The kitti_velodyne reader on generated fixtures: a tiny sequence folder
// with .bin scans, calib.txt, times.txt and a KITTI poses file.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/kitti_velodyne_reader.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;

void writeScan(const fs::path& path, int n, float offset) {
  std::ofstream out(path, std::ios::binary);
  for (int i = 0; i < n; ++i) {
    const float v[4] = {offset + static_cast<float>(i), 2.0f, -1.0f, 0.25f};
    out.write(reinterpret_cast<const char*>(v), sizeof(v));  // the test machine is little-endian
  }
}

// Tr = a 90 deg yaw plus a shift, as a calib.txt line.
const char* kCalib =
    "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n"
    "Tr: 0 -1 0 0.1 1 0 0 0.2 0 0 1 0.3\n";

fs::path makeSequence(const std::string& name, bool with_times) {
  const fs::path dir = omnimapper::testing::scratchDir(name);
  fs::create_directories(dir / "velodyne");
  for (int i = 0; i < 3; ++i) {
    char file[32];
    std::snprintf(file, sizeof(file), "%06d.bin", 5 + i);
    writeScan(dir / "velodyne" / file, 4 + i, static_cast<float>(10 * i));
  }
  { std::ofstream(dir / "calib.txt") << kCalib; }
  if (with_times) std::ofstream(dir / "times.txt") << "1.0\n1.1\n1.25\n";
  // 8 poses: frame k translates k metres along the camera's z (forward).
  std::ofstream gt(dir / "poses.txt");
  for (int k = 0; k < 8; ++k) gt << "1 0 0 0 0 1 0 0 0 0 1 " << k << "\n";
  return dir;
}

TEST(KittiVelodyneReaderTest, ReadsScansStampsAndGroundTruth) {
  const fs::path dir = makeSequence("kitti_velo_basic", true);
  KittiVelodyneOptions o;
  o.folder = dir;
  o.ground_truth = "poses.txt";
  o.ground_truth_dir = dir / "cache";
  auto r = KittiVelodyneReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  auto& reader = **r;
  EXPECT_EQ(reader.numElements(), 3u);
  EXPECT_TRUE(reader.hasCalibration());
  ASSERT_TRUE(reader.setOptions(core::ReaderOptions{core::ReadMode::kStream, {}, {}, false}).ok());
  std::vector<core::Element> elements;
  while (true) {
    auto e = reader.next();
    ASSERT_TRUE(e.ok()) << e.error();
    if (!*e) break;
    elements.push_back(**e);
  }
  ASSERT_EQ(elements.size(), 3u);
  EXPECT_EQ(elements[2].stamp, core::Timestamp(1250000000));
  EXPECT_FALSE(elements[0].hasRaw());  // lazy
  ASSERT_TRUE(reader.load(elements[1]).ok());
  auto cloud = elements[1].rawAs<core::PointCloud>();
  ASSERT_TRUE(cloud);
  ASSERT_EQ(cloud->size(), 5u);
  EXPECT_EQ(cloud->points[3], Eigen::Vector3f(13.f, 2.f, -1.f));
  EXPECT_EQ(cloud->intensity[3], 0.25f);

  // Frames 5..7 (first_frame from the file names); Tr^-1 GT Tr moves the
  // Velodyne along its own axis that Tr maps onto camera z.
  const core::Trajectory& gt = reader.groundTruthTrajectory();
  ASSERT_EQ(gt.size(), 3u);
  const Eigen::Vector3d cam_z_in_velo = reader.T_cam0_velo().rotation().conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(gt.pose(0).translation().isApprox(5.0 * cam_z_in_velo, 1e-9)) << gt.pose(0).toString();
  EXPECT_TRUE(gt.pose(2).translation().isApprox(7.0 * cam_z_in_velo, 1e-9));
  auto path = reader.groundTruthPath();
  ASSERT_TRUE(path.has_value());
  auto back = io::readTrajectory(*path);
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back->size(), 3u);
  EXPECT_EQ(back->stamp(1), core::Timestamp(1100000000));
  EXPECT_TRUE(back->pose(2).isApprox(gt.pose(2), 1e-9));

  o.first_frame = 0;
  auto r0 = KittiVelodyneReader::open(o);
  ASSERT_TRUE(r0.ok());
  EXPECT_TRUE((*r0)->groundTruthTrajectory().pose(0).translation().isApprox(Eigen::Vector3d::Zero(), 1e-12));
}

TEST(KittiVelodyneReaderTest, DefaultStampsAndBareFolder) {
  const fs::path dir = makeSequence("kitti_velo_bare", false);
  KittiVelodyneOptions o;
  o.folder = dir / "velodyne";  // the .bin files directly, no calib, no times
  auto r = KittiVelodyneReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_FALSE((*r)->hasCalibration());
  EXPECT_FALSE((*r)->groundTruthPath().has_value());
  auto e = (*r)->next();
  ASSERT_TRUE(e.ok() && *e);
  EXPECT_EQ((**e).stamp, core::Timestamp(500000000));  // frame 5 * 0.1 s
  EXPECT_TRUE((**e).hasRaw());                          // eager by default
}

TEST(KittiVelodyneReaderTest, ErrorsNameTheFile) {
  const fs::path dir = makeSequence("kitti_velo_errors", true);
  KittiVelodyneOptions o;
  o.folder = dir;
  { std::ofstream(dir / "velodyne" / "000009.bin") << "123"; }
  auto r = KittiVelodyneReader::open(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("000009.bin: 3 bytes is not a multiple of 16"), std::string::npos)
      << r.error();
  fs::remove(dir / "velodyne" / "000009.bin");

  { std::ofstream(dir / "times.txt") << "1.0\nabc\n1.2\n"; }
  r = KittiVelodyneReader::open(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("times.txt:2: expected a time in seconds"), std::string::npos) << r.error();
  { std::ofstream(dir / "times.txt") << "1.0\n0.9\n1.2\n"; }
  r = KittiVelodyneReader::open(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("is not after"), std::string::npos) << r.error();
  { std::ofstream(dir / "times.txt") << "1.0\n1.1\n1.2\n"; }

  { std::ofstream(dir / "calib.txt") << "Tr: 1 0 0\n"; }
  r = KittiVelodyneReader::open(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("calib.txt:1: Tr expects 12 numbers"), std::string::npos) << r.error();
  { std::ofstream(dir / "calib.txt") << kCalib; }

  o.ground_truth = "poses.txt";
  o.first_frame = 6;  // 6 + 3 scans > 8 poses
  r = KittiVelodyneReader::open(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("has 8 poses; first_frame 6 and 3 scans need 9"), std::string::npos)
      << r.error();

  o.ground_truth.clear();
  o.folder = dir / "nothing";
  EXPECT_FALSE(KittiVelodyneReader::open(o).ok());
  fs::create_directories(dir / "empty");
  o.folder = dir / "empty";
  r = KittiVelodyneReader::open(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("no .bin files"), std::string::npos);
}

}  // namespace
}  // namespace omnimapper::plugins
