// Bad RGB-D input end to end (issue 11): a generated 7-Scenes folder (frames
// rendered in the textured box room of tests/plugins/rgbd_scene.h, written
// as JPEG + 16-bit PNG + pose files) with a corrupt JPEG, an all-invalid
// depth image and a depth image of the wrong size, run through `omnimapper
// run` (runner::runMapping) with rgbd_odometry + loop closure, tsdf_mesh and
// pointcloud_map. Never a crash: a corrupt JPEG or a depth image of the wrong
// size stops the run with an error naming the file (the outputs of what was
// read are still written; the image-folder readers decode when the element is
// read, so run.element_errors does not apply -- docs/plugins/seven_scenes.md);
// an all-invalid depth image is data, a tracking loss, and the run completes
// with every output. A missing pose file is an error naming it, or a
// documented skip (missing_pose: skip).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "../plugins/rgbd_scene.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/run_mapping.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

core::CameraIntrinsics smallCamera() { return test::centredCamera(200.0, 160, 120); }

enum class Bad { kNone, kCorruptJpeg, kNoDepth, kWrongSize, kNoPose };

// Frame n of a slow sideways motion, written as 7-Scenes files.
void writeFrame(const fs::path& dir, int n, Bad bad) {
  // Looking down into a corner (floor and two walls: no degenerate direction)
  // along a curved path (so the ground truth is not collinear).
  const Eigen::Quaterniond corner(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX()));
  const core::Pose3 T(
      corner * Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * n, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(0.01 * n, 0.002 * n * n, 0.005 * n));
  const auto f = test::renderBoxRoom(T, 5, smallCamera());
  const int w = static_cast<int>(f->depth.width), h = static_cast<int>(f->depth.height);
  char stem[32];
  std::snprintf(stem, sizeof(stem), "frame-%06d", n);
  cv::Mat color(h, w, CV_8UC3), depth(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const std::uint8_t* c = &f->color.bytes[3 * i];
      color.at<cv::Vec3b>(v, u) = cv::Vec3b(c[2], c[1], c[0]);
      depth.at<std::uint16_t>(v, u) =
          bad == Bad::kNoDepth
              ? 0
              : static_cast<std::uint16_t>(std::lround(1000.0 * f->depth.depth[i]));
    }
  }
  if (bad == Bad::kWrongSize) depth = depth(cv::Rect(0, 0, w / 2, h / 2)).clone();
  ASSERT_TRUE(cv::imwrite((dir / (std::string(stem) + ".depth.png")).string(), depth));
  const fs::path jpg = dir / (std::string(stem) + ".color.jpg");
  if (bad == Bad::kCorruptJpeg) {
    std::ofstream(jpg, std::ios::binary) << "\xff\xd8\xff\xe0 this is not a JPEG";
  } else {
    ASSERT_TRUE(cv::imwrite(jpg.string(), color));
  }
  if (bad == Bad::kNoPose) return;
  std::ofstream pose(dir / (std::string(stem) + ".pose.txt"));
  const Eigen::Matrix4d m = T.matrix();
  for (int r = 0; r < 4; ++r)
    pose << m(r, 0) << " " << m(r, 1) << " " << m(r, 2) << " " << m(r, 3) << "\n";
}

fs::path makeFolder(const std::string& name, const std::vector<Bad>& frames) {
  const fs::path dir = testing::scratchDir(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (std::size_t n = 0; n < frames.size(); ++n) writeFrame(dir, static_cast<int>(n), frames[n]);
  return dir;
}

core::Result<runner::RunSummary> run(const fs::path& data, const fs::path& out,
                                     const std::string& element_errors,
                                     const std::string& missing_pose = "error") {
  const std::string yaml =
      "dataset: {type: seven_scenes, path: " + data.string() +
      ", params: {fx: 200.0, fy: 200.0, cx: 79.5, cy: 59.5, width: 160, height: 120, "
      "missing_pose: " +
      missing_pose +
      "}}\n"
      "plugins:\n"
      "  - {type: rgbd_odometry, name: vo, sensors: [rgbd], params: {stride: 2, "
      "keyframe_distance: 0.015, loop_closure: true, loop_min_time_gap: 0.0, "
      "attach_keyframes: true}}\n"
      "mapper: {dimension: 3}\n"
      "clock: {as_fast_as_possible: true}\n"
      "run: {element_errors: " +
      element_errors +
      "}\n"
      "logging: {level: error}\n"
      "output:\n"
      "  dir: " +
      out.string() +
      "\n"
      "  plugins:\n"
      "    - {type: trajectory, name: trajectory, params: {formats: [tum]}}\n"
      "    - {type: tsdf_mesh, name: mesh, params: {voxel: 0.05, truncation: 0.2, max_depth: "
      "6.0}}\n"
      "    - {type: pointcloud_map, name: map, params: {formats: [ply], voxel: 0.05, "
      "rgbd_max_depth: 6.0}}\n";
  auto config = io::parseConfig(yaml, "bad_input.yaml");
  if (!config.ok()) return config.status();
  core::PluginRegistry registry;
  if (core::Status s = plugins::registerBuiltinPlugins(registry); !s) return s;
  return runner::runMapping(*config, registry);
}

const std::vector<Bad> kFrames = {Bad::kNone,    Bad::kNone,      Bad::kCorruptJpeg, Bad::kNone,
                                  Bad::kNoDepth, Bad::kWrongSize, Bad::kNone,        Bad::kNone};

TEST(RgbdBadInput, FailPolicyStopsAtTheCorruptJpegNamingIt) {
  const fs::path data = makeFolder("rgbd_bad_fail_data", kFrames);
  const fs::path out = testing::scratchDir("rgbd_bad_fail_out");
  auto s = run(data, out, "fail");
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_FALSE(s->status.ok());
  EXPECT_THAT(s->status.message(), HasSubstr("frame-000002.color.jpg"));
  EXPECT_THAT(s->status.message(), HasSubstr("cannot read colour image"));
  // What was read before it is mapped and written.
  EXPECT_TRUE(fs::exists(out / "trajectory.tum"));
  EXPECT_TRUE(fs::exists(out / "mesh.ply"));
}

TEST(RgbdBadInput, DepthOfTheWrongSizeStopsTheRunNamingTheFile) {
  const fs::path data =
      makeFolder("rgbd_bad_size_data", {Bad::kNone, Bad::kNone, Bad::kWrongSize, Bad::kNone});
  const fs::path out = testing::scratchDir("rgbd_bad_size_out");
  auto s = run(data, out, "skip");
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_FALSE(s->status.ok());
  EXPECT_THAT(s->status.message(), HasSubstr("frame-000002.depth.png' is 80x60; expected 160x120"));
  EXPECT_TRUE(fs::exists(out / "trajectory.tum"));
}

// An all-invalid depth image is valid data, not an error: the odometry loses
// tracking there (no factor), the next frames start again, and the loop
// closure (min gap 0 here) joins the pieces; every output is written.
TEST(RgbdBadInput, AllInvalidDepthIsATrackingLossNotAnError) {
  const fs::path data = makeFolder(
      "rgbd_bad_depth_data",
      {Bad::kNone, Bad::kNone, Bad::kNone, Bad::kNoDepth, Bad::kNone, Bad::kNone, Bad::kNone});
  const fs::path out = testing::scratchDir("rgbd_bad_depth_out");
  auto s = run(data, out, "fail");
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_TRUE(s->status.ok()) << s->status.message();
  EXPECT_EQ(s->elements_read, 7u);
  EXPECT_EQ(s->element_errors, 0u);
  for (const char* f : {"trajectory.tum", "mesh.ply", "map.ply"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_GT(fs::file_size(out / "mesh.ply"), 1000u);
  EXPECT_GE(s->loop_closures, 1u);
  EXPECT_EQ(s->poses_unconnected, 1u);  // the blank frame itself: nothing can join it
}

TEST(RgbdBadInput, MissingPoseFileIsAnErrorOrADocumentedSkip) {
  const fs::path data = makeFolder("rgbd_bad_pose_data", {Bad::kNone, Bad::kNoPose, Bad::kNone,
                                                          Bad::kNone, Bad::kNone, Bad::kNone});
  const fs::path out = testing::scratchDir("rgbd_bad_pose_out");
  auto s = run(data, out, "fail");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error(), HasSubstr("frame-000001.pose.txt' does not exist"));
  EXPECT_THAT(s.error(), HasSubstr("missing_pose: skip"));
  auto skipped = run(data, out, "fail", "skip");
  ASSERT_TRUE(skipped.ok()) << skipped.error();
  EXPECT_TRUE(skipped->status.ok()) << skipped->status.message();
  ASSERT_TRUE(skipped->ground_truth.has_value()) << skipped->ground_truth_error;
  // Frame 1 (at 1/30 s) has no reference pose: the written reference skips it.
  std::ifstream gt(out / "ground_truth.tum");
  std::stringstream text;
  text << gt.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("\n0.000000000 "));
  EXPECT_THAT(text.str(), HasSubstr("\n0.066666667 "));
  EXPECT_THAT(text.str(), ::testing::Not(HasSubstr("\n0.033333333 ")));
}

}  // namespace
}  // namespace omnimapper
