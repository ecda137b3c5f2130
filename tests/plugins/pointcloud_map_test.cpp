// pointcloud_map: attached clouds placed at the snapshot's poses, voxel
// filtered, written as binary PCD / PLY; the memory bound is an error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/plugins/pointcloud_map_output.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<const core::PointCloud> cloudOf(const std::vector<Eigen::Vector3f>& pts) {
  auto c = std::make_shared<core::PointCloud>();
  c->points = pts;
  c->width = static_cast<std::uint32_t>(pts.size());
  return c;
}

core::MapSnapshot twoPoseSnapshot() {
  core::MapSnapshot s;
  s.dimension = 3;
  const core::Key a = core::X(0), b = core::X(1);
  s.trajectory = {{core::Timestamp::fromSeconds(1.0), a}, {core::Timestamp::fromSeconds(2.0), b}};
  s.estimates.insert(a, core::Variable::fromPose3(core::Pose3()));
  s.estimates.insert(
      b, core::Variable::fromPose3(
             core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                         Eigen::Vector3d(10.0, 0.0, 0.0))));
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  attached->push_back({a, core::Timestamp::fromSeconds(1.0), "lidar",
                       cloudOf({{1.0f, 0.0f, 0.0f}, {1.01f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f}})});
  attached->push_back(
      {b, core::Timestamp::fromSeconds(2.0), "lidar", cloudOf({{1.0f, 0.0f, 0.0f}})});
  attached->push_back(
      {b, core::Timestamp::fromSeconds(2.0), "other", cloudOf({{5.0f, 5.0f, 5.0f}})});
  s.attached = attached;
  return s;
}

TEST(PointCloudMap, PlacesCloudsAtTheirPosesAndFiltersByVoxel) {
  PointCloudMapOptions o;
  o.voxel = 0.1;
  PointCloudMapStats stats;
  auto map = buildPointCloudMap(twoPoseSnapshot(), o, &stats);
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(stats.clouds, 3u);
  EXPECT_EQ(stats.input_points, 5u);
  ASSERT_EQ(map->size(), 4u);  // the two points 1 cm apart share a voxel
  EXPECT_NEAR((*map)[0].x(), 1.005f, 1e-5);
  // (1, 0, 0) seen from the second pose (10, 0, 0) turned 90 deg: (10, 1, 0).
  EXPECT_NEAR(((*map)[2] - Eigen::Vector3f(10.0f, 1.0f, 0.0f)).norm(), 0.0f, 1e-5);
  o.sensors = {"lidar"};
  auto only = buildPointCloudMap(twoPoseSnapshot(), o, &stats);
  ASSERT_TRUE(only.ok());
  EXPECT_EQ(only->size(), 3u);
}

TEST(PointCloudMap, UsesTheSensorExtrinsic) {
  core::MapSnapshot s = twoPoseSnapshot();
  auto frames = std::make_shared<core::SensorFrames>();
  frames->setStatic("lidar",
                    core::Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, 2.0)));
  s.sensor_frames = frames;
  PointCloudMapOptions o;
  o.voxel = 0.01;
  o.sensors = {"lidar"};
  auto map = buildPointCloudMap(s, o);
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_NEAR((*map)[0].z(), 2.0f, 1e-5);
}

TEST(PointCloudMap, FarApartVoxelsNeverMerge) {
  // 2^21 voxels apart along x: a key packed into 21 bits per axis would make
  // these one voxel (the map used to, before its keys were exact).
  core::MapSnapshot s;
  s.dimension = 3;
  s.trajectory = {{core::Timestamp::fromSeconds(1.0), core::X(0)}};
  s.estimates.insert(core::X(0), core::Variable::fromPose3(core::Pose3()));
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  attached->push_back({core::X(0), core::Timestamp::fromSeconds(1.0), "lidar",
                       cloudOf({{0.0005f, 0.0f, 0.0f}, {2097.1525f, 0.0f, 0.0f}})});
  s.attached = attached;
  PointCloudMapOptions o;
  o.voxel = 0.001;
  auto map = buildPointCloudMap(s, o);
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(map->size(), 2u);
}

TEST(PointCloudMap, TooManyPointsIsAnError) {
  PointCloudMapOptions o;
  o.voxel = 0.001;
  o.max_points = 2;
  auto map = buildPointCloudMap(twoPoseSnapshot(), o);
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(map.error(), ::testing::HasSubstr("max_points = 2"));
}

TEST(PointCloudMap, WritesBinaryPcdAndPly) {
  const fs::path dir = fs::temp_directory_path() / "omnimapper_pointcloud_map_test";
  fs::create_directories(dir);
  core::ParameterMap p("output.map");
  p.set("output_dir", dir.string());
  p.set("formats", "pcd,ply");
  p.set("voxel", 0.05);
  auto options = PointCloudMapOutput::optionsFrom(p);
  ASSERT_TRUE(options.ok()) << options.error();
  PointCloudMapOutput out("map", *options);
  ASSERT_TRUE(out.onFinish(twoPoseSnapshot()).ok());
  EXPECT_EQ(out.lastStats().points, 4u);
  for (const char* ext : {".pcd", ".ply"}) {
    std::ifstream in(dir / (std::string("map") + ext), std::ios::binary);
    ASSERT_TRUE(in) << ext;
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string content = ss.str();
    const std::string marker = std::string(ext) == ".pcd" ? "DATA binary\n" : "end_header\n";
    const auto header_end = content.find(marker);
    ASSERT_NE(header_end, std::string::npos);
    EXPECT_EQ(content.size() - header_end - marker.size(), 4u * 12u) << ext;
    float first[3];
    std::memcpy(first, content.data() + header_end + marker.size(), sizeof(first));
    EXPECT_NEAR(first[0], 1.005f, 1e-5);
  }
  fs::remove_all(dir);
}

TEST(PointCloudMap, BadOptionsNameTheKey) {
  core::ParameterMap p("output.map");
  p.set("voxel", 0.0, 4);
  auto o = PointCloudMapOutput::optionsFrom(p);
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error(), ::testing::HasSubstr("output.map.voxel (line 4)"));
}

}  // namespace
}  // namespace omnimapper::plugins
