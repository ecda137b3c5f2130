// The "seven_scenes" and "redwood" readers on tiny folders written here with
// OpenCV: frame discovery and order, nominal stamps, depth in metres with NaN
// for 0 and 65535, colour in RGB order, intrinsics (defaults, camera file,
// config), the reference poses (7-Scenes pose files, Redwood .log, TUM), and
// every bad input -- missing/corrupt images, wrong sizes, all-invalid depth,
// missing or malformed pose files -- as an error naming the file, or the
// documented skip.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/redwood_reader.h"
#include "omnimapper/plugins/seven_scenes_reader.h"
#include "reader_test_util.h"
#include "rgbd_images.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using omnimapper::testing::errorOf;
using omnimapper::testing::writeFile;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int kW = omnimapper::testing::kImageWidth, kH = omnimapper::testing::kImageHeight;
using omnimapper::testing::writeColor;

// Depth of frame k in mm (testing::depthValue: 0 at (0, 0)) with 65535 at (1, 0).
void writeDepth(const fs::path& path, int k, int w = kW, int h = kH, bool all_invalid = false) {
  cv::Mat m = omnimapper::testing::depthImage(k, w, h);
  m.at<std::uint16_t>(0, 1) = 65535;
  if (all_invalid) m.setTo(0);
  omnimapper::testing::writeImage(path, m);
}

std::string poseText(double x) {
  return "1 0 0 " + std::to_string(x) + "\n0 1 0 0.5\n0 0 1 -1\n0 0 0 1\n";
}

// Frames 0, 1, 3 (a gap) of a 7-Scenes sequence of kW x kH images.
fs::path sevenScenesFixture(const std::string& name) {
  const fs::path dir = omnimapper::testing::scratchDir(name);
  for (int k : {0, 1, 3}) {
    const std::string stem = "frame-00000" + std::to_string(k);
    writeColor(dir / (stem + (k == 1 ? ".color.png" : ".color.jpg")), k);
    writeDepth(dir / (stem + ".depth.png"), k);
    writeFile(dir / (stem + ".pose.txt"), poseText(0.1 * k));
  }
  writeFile(dir / "camera-intrinsics.txt", "5.0e+00 0 4.0\n0 6.0 3.0\n0 0 1\n");
  return dir;
}

RgbdFolderParams params(const fs::path& dir) {
  RgbdFolderParams p;
  p.folder = dir;
  p.width = kW;
  p.height = kH;
  return p;
}

std::shared_ptr<const core::RgbdFrame> frameOf(core::DatasetReader& r, core::Element e) {
  EXPECT_TRUE(r.load(e).ok());
  return e.rawAs<core::RgbdFrame>();
}

TEST(SevenScenesReaderTest, FramesStampsImagesIntrinsicsAndPoses) {
  const fs::path dir = sevenScenesFixture("seven_scenes_basic");
  auto r = openSevenScenes(params(dir));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ((*r)->sensors(), std::vector<std::string>{"rgbd"});
  EXPECT_EQ((*r)->numElements(), 3u);
  const auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  // Stamps: frame number / 30 Hz (frame 2 is absent).
  EXPECT_EQ(elements[0].stamp.nanoseconds(), 0);
  EXPECT_EQ(elements[1].stamp.nanoseconds(), 33333333);
  EXPECT_EQ(elements[2].stamp.nanoseconds(), 100000000);
  auto f = elements[1].rawAs<core::RgbdFrame>();  // eager by default
  ASSERT_TRUE(f);
  EXPECT_DOUBLE_EQ(f->intrinsics.fx, 5.0);  // from camera-intrinsics.txt
  EXPECT_DOUBLE_EQ(f->intrinsics.fy, 6.0);
  EXPECT_DOUBLE_EQ(f->intrinsics.cx, 4.0);
  EXPECT_DOUBLE_EQ(f->intrinsics.cy, 3.0);
  EXPECT_EQ(f->intrinsics.width, 8u);
  EXPECT_TRUE(std::isnan(f->depth.depth[0]));  // 0
  EXPECT_TRUE(std::isnan(f->depth.depth[1]));  // 65535
  EXPECT_FLOAT_EQ(f->depth.depth[2 * kW + 3], 2.023f);
  // Frame 1's colour is a PNG: exact, in RGB order.
  EXPECT_EQ(f->color.bytes[3 * (2 * kW + 3) + 0], 13);
  EXPECT_EQ(f->color.bytes[3 * (2 * kW + 3) + 1], 22);
  EXPECT_EQ(f->color.bytes[3 * (2 * kW + 3) + 2], 199);
  auto gt = (*r)->groundTruth();
  ASSERT_TRUE(gt.has_value());
  ASSERT_EQ(gt->size(), 3u);
  EXPECT_EQ(gt->stamp(2), elements[2].stamp);
  EXPECT_NEAR(gt->pose(2).translation().x(), 0.3, 1e-12);
  EXPECT_NEAR(gt->pose(2).translation().z(), -1.0, 1e-12);
}

TEST(SevenScenesReaderTest, ConfigIntrinsicsDataSubfolderAndRegistry) {
  const fs::path root = omnimapper::testing::scratchDir("seven_scenes_root");
  const fs::path dir = sevenScenesFixture("seven_scenes_sub");
  fs::rename(dir, root / "data");
  core::PluginRegistry registry;
  ASSERT_TRUE(registerSevenScenesReader(registry).ok());
  core::ParameterMap p;
  p.set("path", root.string());
  p.set("fx", 7.0), p.set("fy", 7.5), p.set("cx", 3.5), p.set("cy", 2.5);
  p.set("width", std::int64_t{kW}), p.set("height", std::int64_t{kH});
  p.set("rate_hz", 10.0);
  auto r = registry.createDatasetReader("seven_scenes", "dataset", p);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  EXPECT_EQ(elements[2].stamp.nanoseconds(), 300000000);
  EXPECT_DOUBLE_EQ(elements[0].rawAs<core::RgbdFrame>()->intrinsics.fx, 7.0);
  core::ParameterMap bad;
  bad.set("path", root.string());
  bad.set("fx", 7.0);
  EXPECT_THAT(registry.createDatasetReader("seven_scenes", "d", bad).error(),
              HasSubstr("explicit intrinsics need all of fx, fy, cx, cy"));
  core::ParameterMap typo;
  typo.set("path", root.string());
  typo.set("depth_scael", 1000.0);
  EXPECT_FALSE(registry.createDatasetReader("seven_scenes", "d", typo).ok());
}

TEST(SevenScenesReaderTest, DefaultIntrinsicsWithoutCameraFile) {
  const fs::path dir = sevenScenesFixture("seven_scenes_default_k");
  fs::remove(dir / "camera-intrinsics.txt");
  auto r = openSevenScenes(params(dir));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_DOUBLE_EQ((*r)->intrinsics().fx, 585.0);
  EXPECT_DOUBLE_EQ((*r)->intrinsics().cy, 240.0);
}

TEST(SevenScenesReaderTest, MissingPoseFileIsAnErrorOrADocumentedSkip) {
  const fs::path dir = sevenScenesFixture("seven_scenes_no_pose");
  fs::remove(dir / "frame-000001.pose.txt");
  EXPECT_THAT(errorOf(openSevenScenes(params(dir))),
              HasSubstr("frame-000001.pose.txt' does not exist"));
  RgbdFolderParams p = params(dir);
  p.skip_missing_pose = true;
  auto skipped = openSevenScenes(p);
  ASSERT_TRUE(skipped.ok()) << skipped.error();
  EXPECT_EQ((*skipped)->numElements(), 3u);
  ASSERT_TRUE((*skipped)->groundTruth().has_value());
  EXPECT_EQ((*skipped)->groundTruth()->size(), 2u);
}

TEST(SevenScenesReaderTest, MalformedPoseAndCameraFilesNameTheFile) {
  const fs::path dir = sevenScenesFixture("seven_scenes_bad_pose");
  writeFile(dir / "frame-000003.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  EXPECT_THAT(openSevenScenes(params(dir)).error(),
              HasSubstr("frame-000003.pose.txt': expected a 4x4 matrix (16 numbers), found 12"));
  writeFile(dir / "frame-000003.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n");
  EXPECT_THAT(openSevenScenes(params(dir)).error(), HasSubstr("'nan' is not a finite number"));
  writeFile(dir / "frame-000003.pose.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THAT(openSevenScenes(params(dir)).error(), HasSubstr("is not a rotation"));
  writeFile(dir / "frame-000003.pose.txt", poseText(0.3));
  writeFile(dir / "camera-intrinsics.txt", "5 0 4\n0 6 3\n");
  EXPECT_THAT(openSevenScenes(params(dir)).error(),
              HasSubstr("camera-intrinsics.txt': expected a 3x3 camera matrix"));
}

TEST(SevenScenesReaderTest, BadImagesAreErrorsNamingTheFileAtLoad) {
  const fs::path dir = sevenScenesFixture("seven_scenes_bad_images");
  fs::remove(dir / "frame-000003.color.jpg");
  EXPECT_THAT(openSevenScenes(params(dir)).error(),
              HasSubstr("frame-000003.depth.png' has no colour image"));
  writeColor(dir / "frame-000003.color.jpg", 3);
  writeFile(dir / "frame-000000.depth.png", "\x89PNG\r\n\x1a\n truncated");  // corrupt
  writeFile(dir / "frame-000001.color.png", "not a png");                    // corrupt
  writeDepth(dir / "frame-000003.depth.png", 3, kW + 2, kH);             // wrong size
  auto r = openSevenScenes(params(dir));
  ASSERT_TRUE(r.ok()) << r.error();  // images are read lazily
  core::ReaderOptions lazy;
  lazy.load_raw = false;
  ASSERT_TRUE((*r)->setOptions(lazy).ok());
  auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  core::Status s0 = (*r)->load(elements[0]);
  EXPECT_THAT(s0.message(), HasSubstr("cannot read depth image"));
  EXPECT_THAT(s0.message(), HasSubstr("frame-000000.depth.png"));
  EXPECT_THAT((*r)->load(elements[1]).message(),
              HasSubstr("cannot read colour image '" + (dir / "frame-000001.color.png").string()));
  EXPECT_THAT((*r)->load(elements[2]).message(),
              HasSubstr("frame-000003.depth.png' is 10x6; expected 8x6"));
}

TEST(SevenScenesReaderTest, AllInvalidDepthIsDeliveredAsNaN) {
  const fs::path dir = sevenScenesFixture("seven_scenes_invalid_depth");
  writeDepth(dir / "frame-000001.depth.png", 1, kW, kH, /*all_invalid=*/true);
  auto r = openSevenScenes(params(dir));
  ASSERT_TRUE(r.ok()) << r.error();
  const auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  auto f = elements[1].rawAs<core::RgbdFrame>();
  ASSERT_TRUE(f);
  for (float z : f->depth.depth) EXPECT_TRUE(std::isnan(z));
}

TEST(SevenScenesReaderTest, MissingFolderOrFrames) {
  EXPECT_THAT(openSevenScenes(params("/nonexistent/7scenes")).error(), HasSubstr("does not exist"));
  const fs::path empty = omnimapper::testing::scratchDir("seven_scenes_empty");
  EXPECT_THAT(openSevenScenes(params(empty)).error(), HasSubstr("no frame-NNNNNN.depth.png"));
}

// Redwood/ICL layout: image/ and depth/ for frames 0, 1, 2.
fs::path redwoodFixture(const std::string& name) {
  const fs::path dir = omnimapper::testing::scratchDir(name);
  fs::create_directories(dir / "image");
  fs::create_directories(dir / "depth");
  for (int k = 0; k < 3; ++k) {
    writeColor(dir / "image" / ("0000" + std::to_string(k) + ".png"), k);
    writeDepth(dir / "depth" / ("0000" + std::to_string(k) + ".png"), k);
  }
  std::string log;
  for (int k = 0; k < 4; ++k) {  // one entry more than frames, as ICL's full-sequence file
    log += std::to_string(k) + " " + std::to_string(k) + " " + std::to_string(k + 1) + "\n" +
           poseText(0.25 * k);
  }
  writeFile(dir / "scene-traj.txt", log);
  return dir;
}

TEST(RedwoodReaderTest, FramesAndLogTrajectory) {
  const fs::path dir = redwoodFixture("redwood_basic");
  auto r = openRedwood(params(dir), "");
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_DOUBLE_EQ((*r)->intrinsics().fx, 525.0);
  EXPECT_DOUBLE_EQ((*r)->intrinsics().cx, 319.5);
  const auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  EXPECT_EQ(elements[2].stamp.nanoseconds(), 66666667);
  auto f = elements[2].rawAs<core::RgbdFrame>();
  ASSERT_TRUE(f);
  EXPECT_FLOAT_EQ(f->depth.depth[kW + 1], 3.011f);
  EXPECT_EQ(f->color.bytes[0], 20);
  auto gt = (*r)->groundTruth();
  ASSERT_TRUE(gt.has_value());
  ASSERT_EQ(gt->size(), 3u);
  EXPECT_NEAR(gt->pose(2).translation().x(), 0.5, 1e-12);
  EXPECT_EQ(gt->stamp(1), elements[1].stamp);
}

TEST(RedwoodReaderTest, TumTrajectoryGivesTheStamps) {
  const fs::path dir = redwoodFixture("redwood_tum");
  writeFile(dir / "gt.tum",
            "# t tx ty tz qx qy qz qw\n10.0 1 2 3 0 0 0 1\n10.5 1 2 4 0 0 0 1\n"
            "11.0 1 2 5 0 0 0 1\n");
  auto r = openRedwood(params(dir), "gt.tum");
  ASSERT_TRUE(r.ok()) << r.error();
  const auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  EXPECT_EQ(elements[1].stamp.nanoseconds(), 10500000000);
  EXPECT_NEAR((*r)->groundTruth()->pose(2).translation().z(), 5.0, 1e-12);
  writeFile(dir / "gt.tum", "10.0 1 2 3 0 0 0 1\n");
  EXPECT_THAT(openRedwood(params(dir), "gt.tum").error(), HasSubstr("has 1 poses for 3 frames"));
}

TEST(RedwoodReaderTest, TrajectoryChoiceAndErrors) {
  const fs::path dir = redwoodFixture("redwood_traj_errors");
  writeFile(dir / "estimate.log", "0 0 1\n" + poseText(0.0));
  // A "-traj.txt" is preferred over a .log; "none" drops the ground truth.
  ASSERT_TRUE(openRedwood(params(dir), "").ok());
  auto none = openRedwood(params(dir), "none");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE((*none)->groundTruth().has_value());
  // The estimate has no pose for frames 1 and 2.
  EXPECT_THAT(openRedwood(params(dir), "estimate.log").error(),
              HasSubstr("has no pose for frame 1"));
  RgbdFolderParams skip = params(dir);
  skip.skip_missing_pose = true;
  auto partial = openRedwood(skip, "estimate.log");
  ASSERT_TRUE(partial.ok()) << partial.error();
  EXPECT_EQ((*partial)->groundTruth()->size(), 1u);
  EXPECT_THAT(openRedwood(params(dir), "missing.log").error(),
              HasSubstr("missing.log' does not exist"));
  writeFile(dir / "short.log", "0 0 1\n1 0 0 0\n0 1 0 0\n");
  EXPECT_THAT(openRedwood(params(dir), "short.log").error(),
              HasSubstr("short.log:3: the matrix of frame 0 ends after 2 of 4 rows"));
  writeFile(dir / "bad.log", "0 0 1\n" + poseText(0.0) + "0 zero 1\n" + poseText(0.0));
  EXPECT_THAT(openRedwood(params(dir), "bad.log").error(),
              HasSubstr("bad.log:6: expected a .log header"));
  writeFile(dir / "dup.log", "0 0 1\n" + poseText(0.0) + "0 0 1\n" + poseText(0.0));
  EXPECT_THAT(openRedwood(params(dir), "dup.log").error(), HasSubstr("frame 0 appears twice"));
  writeFile(dir / "other-traj.txt", "0 0 1\n" + poseText(0.0));
  EXPECT_THAT(openRedwood(params(dir), "").error(), HasSubstr("several trajectory files"));
}

TEST(RedwoodReaderTest, LayoutErrors) {
  const fs::path dir = redwoodFixture("redwood_layout");
  fs::remove(dir / "image" / "00002.png");
  EXPECT_THAT(openRedwood(params(dir), "").error(),
              HasSubstr("00002.png' has no colour image image/00002.jpg or .png"));
  fs::remove_all(dir / "image");
  EXPECT_THAT(openRedwood(params(dir), "").error(), HasSubstr("no image/ in"));
}

TEST(RedwoodReaderTest, RegistryCameraFileAndMissingDepthImage) {
  const fs::path dir = redwoodFixture("redwood_registry");
  writeFile(dir / "camera-intrinsics.txt", "9 0 4\n0 9 3\n0 0 1\n");
  core::PluginRegistry registry;
  ASSERT_TRUE(registerRedwoodReader(registry).ok());
  core::ParameterMap p;
  p.set("path", dir.string());
  p.set("width", std::int64_t{kW}), p.set("height", std::int64_t{kH});
  p.set("trajectory", std::string("scene-traj.txt"));
  p.set("missing_pose", std::string("skip"));
  auto r = registry.createDatasetReader("redwood", "dataset", p);
  ASSERT_TRUE(r.ok()) << r.error();
  core::ReaderOptions lazy;
  lazy.load_raw = false;
  ASSERT_TRUE((*r)->setOptions(lazy).ok());
  auto elements = omnimapper::testing::drain(**r);
  ASSERT_EQ(elements.size(), 3u);
  auto f = frameOf(**r, elements[0]);
  ASSERT_TRUE(f);
  EXPECT_DOUBLE_EQ(f->intrinsics.fx, 9.0);
  fs::remove(dir / "depth" / "00001.png");  // vanished after open
  EXPECT_THAT(
      (*r)->load(elements[1]).message(),
      HasSubstr("depth image '" + (dir / "depth" / "00001.png").string() + "' does not exist"));
  core::ParameterMap bad = p;
  bad.set("missing_pose", std::string("ignore"));
  EXPECT_THAT(registry.createDatasetReader("redwood", "d", bad).error(),
              HasSubstr("expected error or skip"));
}

}  // namespace
}  // namespace omnimapper::plugins
