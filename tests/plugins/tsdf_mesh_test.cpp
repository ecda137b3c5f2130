// tsdf_mesh and the coloured pointcloud_map on RGB-D frames rendered in a
// textured box room (rgbd_scene.h) and attached to poses of a snapshot: the
// mesh lies on the walls, follows the poses, is written as a PLY that reads
// back; bad frames are errors naming the frame, empty depth is no crash.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "omnimapper/plugins/pointcloud_map_output.h"
#include "omnimapper/plugins/tsdf_mesh_output.h"
#include "rgbd_scene.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;
using core::Pose3;
using ::testing::HasSubstr;

const Eigen::Vector3d kLo(-2.0, -1.5, -2.0), kHi(2.0, 1.5, 3.0);

// Distance from p to the nearest wall of the box (p inside).
double wallDistance(const Eigen::Vector3f& p) {
  double d = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    d = std::min({d, std::abs(p(a) - kLo(a)), std::abs(p(a) - kHi(a))});
  }
  return d;
}

Pose3 view(double yaw) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())),
               Eigen::Vector3d(0.1 * yaw, 0.0, -0.2));
}

// Frames from `truth` attached to poses whose estimates are `estimate`.
core::MapSnapshot snapshotOf(const std::vector<Pose3>& truth, const std::vector<Pose3>& estimate,
                             core::CameraIntrinsics k = test::vgaIntrinsics()) {
  core::MapSnapshot s;
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const core::Key key = core::X(i);
    const auto t = core::Timestamp::fromSeconds(static_cast<double>(i));
    s.trajectory.emplace(t, key);
    s.estimates.insert(key, core::Variable::fromPose3(estimate[i]));
    attached->push_back({key, t, "rgbd", test::renderBoxRoom(truth[i], 1, k)});
  }
  s.attached = attached;
  return s;
}

core::CameraIntrinsics qvga() { return test::centredCamera(262.5, 320, 240); }

TEST(TsdfMeshTest, MeshLiesOnTheWallsAndReadsBack) {
  const std::vector<Pose3> poses = {view(0.0), view(0.4), view(-0.4)};
  const core::MapSnapshot s = snapshotOf(poses, poses, qvga());
  TsdfMeshOptions o;
  o.voxel = 0.03;
  o.truncation = 0.12;
  o.max_depth = 6.0;
  TsdfMeshStats stats;
  auto mesh = buildTsdfMesh(s, o, &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.error();
  EXPECT_EQ(stats.frames, 3u);
  EXPECT_GT(mesh->vertices.size(), 5000u);
  ASSERT_EQ(mesh->colors.size(), mesh->vertices.size());
  std::size_t on_wall = 0;
  for (const auto& p : mesh->vertices) on_wall += wallDistance(p) < 0.5 * o.voxel ? 1 : 0;
  EXPECT_GT(static_cast<double>(on_wall) / mesh->vertices.size(), 0.97);
  // Inside the observed part the surface is closed: boundary edges only
  // along the border of the view, a small fraction of all edges.
  EXPECT_LT(static_cast<double>(mesh->boundaryEdges()) / (3.0 * mesh->triangles.size()), 0.05);

  const fs::path dir = fs::temp_directory_path() / "omnimapper_tsdf_mesh_test";
  fs::create_directories(dir);
  ASSERT_TRUE(writeMeshPly(dir / "mesh.ply", *mesh).ok());
  std::ifstream in(dir / "mesh.ply", std::ios::binary);
  std::string header, line;
  while (std::getline(in, line) && line != "end_header") header += line + "\n";
  EXPECT_THAT(header, HasSubstr("element vertex " + std::to_string(mesh->vertices.size())));
  EXPECT_THAT(header, HasSubstr("element face " + std::to_string(mesh->triangles.size())));
  EXPECT_THAT(header, HasSubstr("property uchar red"));
  const std::streampos body = in.tellg();
  in.seekg(0, std::ios::end);
  EXPECT_EQ(static_cast<std::size_t>(in.tellg() - body),
            mesh->vertices.size() * 15 + mesh->triangles.size() * 13);
  fs::remove_all(dir);
}

TEST(TsdfMeshTest, TheMeshFollowsTheOptimisedPoses) {
  // Estimates shifted by 0.5 m along x: the mesh moves with them.
  const std::vector<Pose3> truth = {view(0.0)};
  const Pose3 shift(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5, 0.0, 0.0));
  TsdfMeshOptions o;
  o.voxel = 0.03;
  o.truncation = 0.12;
  o.max_depth = 6.0;
  auto mesh = buildTsdfMesh(snapshotOf(truth, {shift * truth[0]}, qvga()), o);
  ASSERT_TRUE(mesh.ok()) << mesh.error();
  ASSERT_GT(mesh->vertices.size(), 1000u);
  std::size_t shifted = 0;
  for (const auto& p : mesh->vertices) {
    shifted += wallDistance(p - Eigen::Vector3f(0.5f, 0.0f, 0.0f)) < 0.5 * o.voxel ? 1 : 0;
  }
  EXPECT_GT(static_cast<double>(shifted) / mesh->vertices.size(), 0.97);
}

TEST(TsdfMeshTest, BadFramesAreErrorsAndEmptyDepthIsNoCrash) {
  TsdfMeshOptions o;
  o.voxel = 0.05;
  o.truncation = 0.2;
  core::MapSnapshot s = snapshotOf({view(0.0)}, {view(0.0)}, qvga());
  // All-invalid depth: integrated, nothing to extract.
  auto blank = std::make_shared<core::RgbdFrame>(
      *std::dynamic_pointer_cast<const core::RgbdFrame>((*s.attached)[0].data));
  std::fill(blank->depth.depth.begin(), blank->depth.depth.end(),
            std::numeric_limits<float>::quiet_NaN());
  auto attached = std::make_shared<std::vector<core::AttachedData>>(*s.attached);
  (*attached)[0].data = blank;
  s.attached = attached;
  TsdfMeshStats stats;
  auto mesh = buildTsdfMesh(s, o, &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.error();
  EXPECT_EQ(stats.frames, 1u);
  EXPECT_TRUE(mesh->vertices.empty());
  // Intrinsics that disagree with the depth size.
  auto wrong = std::make_shared<core::RgbdFrame>(*blank);
  wrong->intrinsics.width = 640;
  (*attached)[0].data = wrong;
  EXPECT_THAT(buildTsdfMesh(s, o).error(), HasSubstr("depth 320x240 but intrinsics 640x240"));
  // Colour of another size.
  auto color = std::make_shared<core::RgbdFrame>(*blank);
  color->color.width = 100;
  (*attached)[0].data = color;
  EXPECT_THAT(buildTsdfMesh(s, o).error(), HasSubstr("colour 100x240 does not match depth"));
  // No frame at all: an empty mesh.
  core::MapSnapshot none;
  auto empty = buildTsdfMesh(none, o, &stats);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(stats.frames, 0u);
}

TEST(TsdfMeshTest, OptionsComeFromTheSchema) {
  core::ParameterMap p;
  p.set("voxel", 0.02);
  p.set("truncation", 0.08);
  auto o = TsdfMeshOutput::optionsFrom(p);
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_DOUBLE_EQ(o->voxel, 0.02);
  p.set("truncation", 0.01);
  EXPECT_THAT(TsdfMeshOutput::optionsFrom(p).error(), HasSubstr("truncation"));
  core::ParameterMap typo;
  typo.set("voxl", 0.02);
  EXPECT_THAT(TsdfMeshOutput::optionsFrom(typo).error(), HasSubstr("voxl"));
}

TEST(ColoredPointCloudMapTest, RgbdFramesGiveColouredPointsOnTheWalls) {
  const std::vector<Pose3> poses = {view(0.0), view(0.3)};
  const core::MapSnapshot s = snapshotOf(poses, poses, qvga());
  PointCloudMapOptions o;
  o.voxel = 0.02;
  o.rgbd_stride = 2;
  o.rgbd_max_depth = 6.0;
  PointCloudMapStats stats;
  auto map = buildColoredPointCloudMap(s, o, &stats);
  ASSERT_TRUE(map.ok()) << map.error();
  EXPECT_EQ(stats.clouds, 2u);
  ASSERT_GT(map->points.size(), 5000u);
  ASSERT_EQ(map->rgb.size(), map->points.size());
  std::size_t on_wall = 0, grey = 0;
  for (std::size_t i = 0; i < map->points.size(); ++i) {
    on_wall += wallDistance(map->points[i]) < 1e-3 ? 1 : 0;
    const std::uint32_t c = map->rgb[i];
    grey += ((c >> 16) & 0xff) == ((c >> 8) & 0xff) && ((c >> 8) & 0xff) == (c & 0xff) ? 1 : 0;
  }
  // Voxels across an edge of the box average two walls: a few off both.
  EXPECT_GT(static_cast<double>(on_wall) / map->points.size(), 0.97);
  EXPECT_EQ(grey, map->points.size());  // the texture is grey: R = G = B survives averaging

  const fs::path dir = fs::temp_directory_path() / "omnimapper_colored_map_test";
  fs::create_directories(dir);
  ASSERT_TRUE(writePcd(dir / "map.pcd", *map).ok());
  ASSERT_TRUE(writePly(dir / "map.ply", *map).ok());
  std::ifstream pcd(dir / "map.pcd", std::ios::binary);
  std::stringstream text;
  text << pcd.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F"));
  EXPECT_EQ(fs::file_size(dir / "map.ply") > map->points.size() * 15, true);
  fs::remove_all(dir);
  // color: false drops it.
  o.color = false;
  auto plain = buildColoredPointCloudMap(s, o);
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->rgb.empty());
}

}  // namespace
}  // namespace omnimapper::plugins
