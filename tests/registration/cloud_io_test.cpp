// Cloud files for registration: KITTI .bin (our reader, on a generated
// fixture) and PCD / PLY through PCL.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "omnimapper/registration/cloud_io.h"
#include "test_data.h"

namespace omnimapper::registration {
namespace {

namespace fs = std::filesystem;

void writeBin(const fs::path& path, const std::vector<float>& values, std::size_t extra_bytes = 0) {
  std::ofstream out(path, std::ios::binary);
  for (float v : values) {
    unsigned char b[4];
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int i = 0; i < 4; ++i) b[i] = static_cast<unsigned char>((u >> (8 * i)) & 0xFF);  // LE
    out.write(reinterpret_cast<const char*>(b), 4);
  }
  for (std::size_t i = 0; i < extra_bytes; ++i) out.put('\0');
}

TEST(CloudIoTest, ReadsKittiBin) {
  const fs::path dir = omnimapper::testing::scratchDir("reg_cloud_io_bin");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  writeBin(dir / "000000.bin", {1.5f, -2.f, 0.25f, 0.5f, 10.f, 20.f, -1.f, 0.f, nan, 0.f, 0.f, 1.f});
  auto cloud = readKittiBin(dir / "000000.bin");
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  ASSERT_EQ((*cloud)->size(), 3u);
  EXPECT_EQ((*cloud)->width, 3u);
  EXPECT_EQ((*cloud)->points[0], Eigen::Vector3f(1.5f, -2.f, 0.25f));
  EXPECT_EQ((*cloud)->intensity[0], 0.5f);
  EXPECT_EQ((*cloud)->points[1], Eigen::Vector3f(10.f, 20.f, -1.f));
  EXPECT_TRUE(std::isnan((*cloud)->points[2].x()));
  std::size_t dropped = 0;
  auto pts = readCloudFile(dir / "000000.bin", &dropped);
  ASSERT_TRUE(pts.ok());
  EXPECT_EQ(pts->size(), 2u);
  EXPECT_EQ(dropped, 1u);

  writeBin(dir / "bad.bin", {1.f, 2.f, 3.f, 4.f}, 5);
  auto bad = readKittiBin(dir / "bad.bin");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("bad.bin: 21 bytes is not a multiple of 16"), std::string::npos)
      << bad.error();
  EXPECT_FALSE(readKittiBin(dir / "missing.bin").ok());
  writeBin(dir / "empty.bin", {});
  auto empty = readKittiBin(dir / "empty.bin");
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ((*empty)->size(), 0u);
}

TEST(CloudIoTest, ReadsPcdAndPlyAndRejectsOthers) {
  const fs::path dir = omnimapper::testing::scratchDir("reg_cloud_io_pcl");
  pcl::PointCloud<pcl::PointXYZ> pc;
  pc.push_back(pcl::PointXYZ(1.f, 2.f, 3.f));
  pc.push_back(pcl::PointXYZ(-1.f, 0.5f, 2.f));
  pc.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f));
  pc.is_dense = false;
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "a.pcd").string(), pc), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary((dir / "a.ply").string(), pc), 0);
  for (const char* name : {"a.pcd", "a.ply"}) {
    std::size_t dropped = 0;
    auto pts = readCloudFile(dir / name, &dropped);
    ASSERT_TRUE(pts.ok()) << name << ": " << pts.error();
    ASSERT_EQ(pts->size(), 2u) << name;
    EXPECT_EQ(dropped, 1u) << name;
    EXPECT_TRUE((*pts)[1].isApprox(Eigen::Vector3d(-1.0, 0.5, 2.0))) << name;
  }
  auto txt = readCloudFile(dir / "a.xyz");
  ASSERT_FALSE(txt.ok());
  EXPECT_NE(txt.error().find("unknown point-cloud extension '.xyz'"), std::string::npos);
  EXPECT_FALSE(readCloudFile(dir / "missing.pcd").ok());
}

}  // namespace
}  // namespace omnimapper::registration
