// The report's own PCD / PLY reader (src/report/map_cloud.h): the files the
// pointcloud_map output writes, the ASCII variants, and headers that lie.
#include "map_cloud.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>

#include "cli_test_util.h"
#include "omnimapper/plugins/pointcloud_map_output.h"

namespace omnimapper::report::detail {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class MapCloudTest : public testing::ScratchDirTest {};

const std::vector<Eigen::Vector3f> kPoints = {{1.5f, -2.0f, 0.25f}, {0.0f, 3.0f, -1.0f}};

void expectPoints(const std::vector<Eigen::Vector3d>& got) {
  ASSERT_EQ(got.size(), kPoints.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(got[i].isApprox(kPoints[i].cast<double>())) << i << ": " << got[i].transpose();
  }
}

TEST_F(MapCloudTest, ReadsWhatPointcloudMapWrites) {
  ASSERT_TRUE(plugins::writePcd(dir_ / "map.pcd", kPoints).ok());
  ASSERT_TRUE(plugins::writePly(dir_ / "map.ply", kPoints).ok());
  auto pcd = readMapCloud(dir_ / "map.pcd");
  ASSERT_TRUE(pcd.ok()) << pcd.error();
  expectPoints(*pcd);
  auto ply = readMapCloud(dir_ / "map.ply");
  ASSERT_TRUE(ply.ok()) << ply.error();
  expectPoints(*ply);
}

TEST_F(MapCloudTest, ReadsAsciiFilesWithMoreFieldsAndDropsNonFinitePoints) {
  std::ofstream(dir_ / "a.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS intensity x y z\n"
                                   "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                                   "POINTS 3\nDATA ascii\n7 1.5 -2 0.25\n8 nan 0 0\n9 0 3 -1\n";
  auto pcd = readMapCloud(dir_ / "a.pcd");
  ASSERT_TRUE(pcd.ok()) << pcd.error();
  expectPoints(*pcd);
  std::ofstream(dir_ / "a.ply") << "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\n"
                                   "property double y\nproperty double z\nproperty uchar red\n"
                                   "element face 0\nproperty list uchar int vertex_indices\n"
                                   "end_header\n1.5 -2 0.25 255\n0 3 -1 0\n";
  auto ply = readMapCloud(dir_ / "a.ply");
  ASSERT_TRUE(ply.ok()) << ply.error();
  expectPoints(*ply);
}

TEST_F(MapCloudTest, ReadsDoublesAndBigEndianPly) {
  std::string body;
  for (const auto& p : kPoints) {
    for (int a = 0; a < 3; ++a) {
      const double v = p[a];
      unsigned char b[8];
      std::memcpy(b, &v, 8);
      for (int k = 7; k >= 0; --k) body.push_back(static_cast<char>(b[k]));  // big-endian
    }
  }
  std::ofstream(dir_ / "be.ply", std::ios::binary)
      << "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\n"
         "property double y\nproperty double z\nend_header\n"
      << body;
  auto ply = readMapCloud(dir_ / "be.ply");
  ASSERT_TRUE(ply.ok()) << ply.error();
  expectPoints(*ply);
}

TEST_F(MapCloudTest, AHeaderThatDeclaresMoreThanTheFileHoldsIsRefused) {
  std::ofstream(dir_ / "big.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                     "COUNT 1 1 1\nWIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\n"
                                     "DATA binary\n0123456789ab";
  auto big = readMapCloud(dir_ / "big.pcd");
  ASSERT_FALSE(big.ok());
  EXPECT_THAT(big.error(), HasSubstr("declares 4000000000 points"));
  EXPECT_THAT(big.error(), HasSubstr("only 12 bytes"));
  std::ofstream(dir_ / "big.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 99\n"
                                     "property float x\nproperty float y\nproperty float z\n"
                                     "end_header\n";
  EXPECT_THAT(readMapCloud(dir_ / "big.ply").error(), HasSubstr("declares 99 points"));
}

TEST_F(MapCloudTest, UnsupportedOrBrokenFilesNameTheFileAndTheReason) {
  std::ofstream(dir_ / "c.pcd")
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n";
  EXPECT_THAT(readMapCloud(dir_ / "c.pcd").error(),
              HasSubstr((dir_ / "c.pcd").string() + ": binary_compressed PCD"));
  std::ofstream(dir_ / "noz.pcd") << "FIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nPOINTS 0\n"
                                     "DATA ascii\n";
  EXPECT_THAT(readMapCloud(dir_ / "noz.pcd").error(), HasSubstr("no 'z' field"));
  std::ofstream(dir_ / "text.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\n"
                                      "DATA ascii\n1 2 abc\n";
  EXPECT_THAT(readMapCloud(dir_ / "text.pcd").error(), HasSubstr("'abc' is not a number"));
  std::ofstream(dir_ / "junk.ply") << "hello\n";
  EXPECT_THAT(readMapCloud(dir_ / "junk.ply").error(), HasSubstr("neither a PCD file nor a PLY"));
  EXPECT_FALSE(readMapCloud(dir_ / "missing.pcd").ok());
}

}  // namespace
}  // namespace omnimapper::report::detail
