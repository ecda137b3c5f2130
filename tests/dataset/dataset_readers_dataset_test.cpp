// The two readers on real files from ../shared/data: PCL's test clouds in
// every encoding (checked against PCL's own typed loader), the PCL grabber
// sequence with stamps from its file names, and two real TUM frames
// (slambook) laid out as a TUM sequence in a scratch folder and checked
// against a direct OpenCV read.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "omnimapper/plugins/pcd_sequence_reader.h"
#include "omnimapper/plugins/tum_rgbd_reader.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;
namespace fs = std::filesystem;

fs::path pclData(const std::string& name) {
  return omnimapper::testing::dataPath("pointclouds/pcl/" + name);
}

TEST(PcdDatasetTest, BunnyAsciiMatchesPclTypedLoader) {
  auto read = readPcdFile(pclData("bunny.pcd"));
  ASSERT_TRUE(read.ok()) << read.error();
  const core::PointCloud& c = **read;
  ASSERT_EQ(c.size(), 397u);
  EXPECT_FALSE(c.organized());
  pcl::PointCloud<pcl::PointXYZ> ref;
  ASSERT_EQ(pcl::io::loadPCDFile(pclData("bunny.pcd").string(), ref), 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c.points[i], Eigen::Vector3f(ref[i].x, ref[i].y, ref[i].z)) << i;
  }
}

TEST(PcdDatasetTest, MilkBinaryCompressed) {
  auto read = readPcdFile(pclData("milk.pcd"));
  ASSERT_TRUE(read.ok()) << read.error();
  const core::PointCloud& c = **read;
  ASSERT_EQ(c.size(), 13704u);
  pcl::PointCloud<pcl::PointXYZ> ref;
  ASSERT_EQ(pcl::io::loadPCDFile(pclData("milk.pcd").string(), ref), 0);
  for (std::size_t i = 0; i < c.size(); i += 97) {
    EXPECT_EQ(c.points[i], Eigen::Vector3f(ref[i].x, ref[i].y, ref[i].z)) << i;
  }
  for (const auto& p : c.points) ASSERT_TRUE(p.allFinite());
}

TEST(PcdDatasetTest, TableSceneIsOrganisedWithNansAndColour) {
  auto read = readPcdFile(pclData("table_scene_mug_stereo_textured.pcd"));
  ASSERT_TRUE(read.ok()) << read.error();
  const core::PointCloud& c = **read;
  EXPECT_TRUE(c.organized());
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  ASSERT_EQ(c.size(), 640u * 480u);
  ASSERT_TRUE(c.hasColor());
  pcl::PointCloud<pcl::PointXYZRGBA> ref;
  ASSERT_EQ(pcl::io::loadPCDFile(pclData("table_scene_mug_stereo_textured.pcd").string(), ref), 0);
  std::size_t nans = 0, ref_nans = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool invalid = std::isnan(c.points[i].z());
    nans += invalid ? 1 : 0;
    ref_nans += std::isnan(ref[i].z) ? 1 : 0;
    if (!invalid) {
      ASSERT_EQ(c.points[i], Eigen::Vector3f(ref[i].x, ref[i].y, ref[i].z)) << i;
      ASSERT_EQ(c.rgb[i], ref[i].rgba & 0x00FFFFFFu) << i;
    }
  }
  EXPECT_GT(nans, 1000u);
  EXPECT_LT(nans, c.size() / 2);
  EXPECT_EQ(nans, ref_nans);
}

TEST(PcdDatasetTest, GrabberSequenceStampsFromNames) {
  PcdSequenceOptions o;
  o.folder = omnimapper::testing::dataPath("pointclouds/pcl_grabber_sequence");
  auto r = PcdSequenceReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ((*r)->stats().stamp_source, "names");
  ASSERT_EQ((*r)->extent()->elements, 3u);
  // 2012-12-14T14:22:55 UTC = 1355494975 s.
  const Timestamp expected[] = {Timestamp(1355494975814212000LL), Timestamp(1355494976068683000LL),
                                Timestamp(1355494976332395000LL)};
  for (int i = 0; i < 3; ++i) {
    auto e = (*r)->next();
    ASSERT_TRUE(e.ok() && e->has_value()) << e.error();
    EXPECT_EQ((*e)->stamp, expected[i]);
    EXPECT_EQ((*e)->sensor, "lidar");
    auto c = (*e)->rawAs<core::PointCloud>();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->width, 640u);
    EXPECT_EQ(c->height, 480u);
    EXPECT_TRUE(c->hasColor());
  }
  auto end = (*r)->next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

// A TUM layout over the real slambook frames (symlinks, scratch folder only).
fs::path tumPair() {
  const fs::path src = omnimapper::testing::dataPath("rgbd/slambook_tum_pair");
  const fs::path dir = omnimapper::testing::scratchDir("tum_slambook_pair");
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  for (int k = 1; k <= 2; ++k) {
    fs::create_symlink(src / (std::to_string(k) + ".png"),
                       dir / "rgb" / (std::to_string(k) + ".png"));
    fs::create_symlink(src / (std::to_string(k) + "_depth.png"),
                       dir / "depth" / (std::to_string(k) + ".png"));
  }
  std::ofstream(dir / "rgb.txt")
      << "# timestamp filename\n1.000000 rgb/1.png\n2.000000 rgb/2.png\n";
  std::ofstream(dir / "depth.txt")
      << "# timestamp filename\n1.010000 depth/1.png\n2.010000 depth/2.png\n";
  return dir;
}

TEST(TumRgbdDatasetTest, SlambookFramesMatchADirectOpenCvRead) {
  const fs::path dir = tumPair();
  TumRgbdOptions o;
  o.folder = dir;
  o.camera = TumCamera::kFreiburg2;
  o.cloud = true;
  auto r = TumRgbdReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ((*r)->stats().pairs, 2u);
  const fs::path src = omnimapper::testing::dataPath("rgbd/slambook_tum_pair");
  for (int k = 1; k <= 2; ++k) {
    SCOPED_TRACE(k);
    auto e = (*r)->next();
    ASSERT_TRUE(e.ok() && e->has_value()) << e.error();
    EXPECT_EQ((*e)->stamp, Timestamp(1010000000LL + 1000000000LL * (k - 1)));
    auto f = (*e)->rawAs<core::RgbdFrame>();
    ASSERT_TRUE(f && f->cloud);
    const cv::Mat depth =
        cv::imread((src / (std::to_string(k) + "_depth.png")).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat color =
        cv::imread((src / (std::to_string(k) + ".png")).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(depth.type(), CV_16UC1);
    ASSERT_EQ(depth.cols, 640);
    ASSERT_EQ(depth.rows, 480);
    ASSERT_EQ(f->depth.width, 640u);
    ASSERT_EQ(f->intrinsics.width, 640u);
    EXPECT_DOUBLE_EQ(f->intrinsics.fx, 520.9);
    std::size_t zeros = 0, nans = 0, checked = 0;
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const std::uint16_t raw = depth.at<std::uint16_t>(v, u);
        const float d = f->depth.depth[v * 640 + u];
        const Eigen::Vector3f& p = f->cloud->points[v * 640 + u];
        if (raw == 0) {
          ++zeros;
          ASSERT_TRUE(std::isnan(d));
          ASSERT_TRUE(std::isnan(p.z()));
          continue;
        }
        ASSERT_EQ(d, static_cast<float>(raw / 5000.0)) << u << "," << v;
        if ((u * 7 + v * 13) % 101 == 0) {
          // The back-projection with TUM's freiburg2 intrinsics.
          EXPECT_FLOAT_EQ(p.x(), static_cast<float>((u - 325.1) * d / 520.9));
          EXPECT_FLOAT_EQ(p.y(), static_cast<float>((v - 249.7) * d / 521.0));
          EXPECT_FLOAT_EQ(p.z(), d);
          ++checked;
        }
        const cv::Vec3b bgr = color.at<cv::Vec3b>(v, u);
        const std::uint8_t* rgb = &f->color.bytes[3 * (v * 640 + u)];
        ASSERT_EQ(rgb[0], bgr[2]);
        ASSERT_EQ(rgb[2], bgr[0]);
      }
    }
    for (float d : f->depth.depth) nans += std::isnan(d) ? 1 : 0;
    EXPECT_EQ(nans, zeros);
    EXPECT_GT(zeros, 0u);               // a real Kinect frame has holes
    EXPECT_LT(zeros, 640u * 480u / 2);  // ... but mostly depth
    EXPECT_GT(checked, 100u);
  }
}

}  // namespace
}  // namespace omnimapper::plugins
