// Cloud files for registration. KITTI .bin is parsed here; PCD and PLY go
// through PCL (the reference I/O), whose headers stay in this file.
#include "omnimapper/registration/cloud_io.h"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "omnimapper/io/pcd_header.h"

namespace omnimapper::registration {

namespace fs = std::filesystem;
using core::Result;
using core::Status;

namespace {

bool hostIsLittleEndian() {
  const std::uint32_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

float littleEndianFloat(const char* p, bool swap) {
  char b[4] = {p[0], p[1], p[2], p[3]};
  if (swap) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
  float v;
  std::memcpy(&v, b, 4);
  return v;
}

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

Result<std::shared_ptr<const core::PointCloud>> readKittiBin(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Status::Error(path.string() + ": no such KITTI .bin file");
  }
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (ec) return Status::Error(path.string() + ": cannot get the file size: " + ec.message());
  // KITTI's devkit: each point is 4 float32 (x, y, z, reflectance).
  if (bytes % 16 != 0) {
    return Status::Error(path.string() + ": " + std::to_string(bytes) +
                         " bytes is not a multiple of 16 (a KITTI .bin holds float32 x, y, z, "
                         "reflectance per point)");
  }
  std::ifstream in(path, std::ios::binary);
  std::string data(static_cast<std::size_t>(bytes), '\0');
  if (!in || !in.read(data.data(), static_cast<std::streamsize>(bytes))) {
    return Status::Error(path.string() + ": cannot read the file");
  }
  const std::size_t n = static_cast<std::size_t>(bytes / 16);
  const bool swap = !hostIsLittleEndian();
  auto cloud = std::make_shared<core::PointCloud>();
  cloud->points.resize(n);
  cloud->intensity.resize(n);
  cloud->width = static_cast<std::uint32_t>(n);
  cloud->height = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const char* p = data.data() + 16 * i;
    cloud->points[i] = Eigen::Vector3f(littleEndianFloat(p, swap), littleEndianFloat(p + 4, swap),
                                       littleEndianFloat(p + 8, swap));
    cloud->intensity[i] = littleEndianFloat(p + 12, swap);
  }
  return std::shared_ptr<const core::PointCloud>(std::move(cloud));
}

Result<Points> readCloudFile(const fs::path& path, std::size_t* dropped_nan) {
  const std::string ext = lowerExtension(path);
  if (ext == ".bin") {
    auto cloud = readKittiBin(path);
    if (!cloud.ok()) return cloud.status();
    return toPoints(**cloud, dropped_nan);
  }
  if (ext != ".pcd" && ext != ".ply") {
    return Status::Error(path.string() + ": unknown point-cloud extension '" + ext +
                         "' (expected .pcd, .ply or .bin)");
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Status::Error(path.string() + ": no such file");
  if (ext == ".pcd") {
    // PCL would size its buffer from a corrupt header first (std::bad_alloc).
    if (Status s = io::checkPcdPointCount(path); !s)
      return Status::Error(path.string() + ": " + s.message());
  }
  pcl::PointCloud<pcl::PointXYZ> pc;
  int rc = -1;
  try {
    rc = ext == ".pcd" ? pcl::io::loadPCDFile(path.string(), pc)
                       : pcl::io::loadPLYFile(path.string(), pc);
  } catch (const std::exception& e) {
    return Status::Error(path.string() + ": cannot read the " + ext.substr(1) + " file: " +
                         e.what());
  }
  if (rc < 0) {
    return Status::Error(path.string() + ": cannot read the " + ext.substr(1) +
                         " file (PCL's reason is on stderr)");
  }
  Points raw;
  raw.reserve(pc.size());
  for (const auto& p : pc.points) raw.emplace_back(p.x, p.y, p.z);
  return finitePoints(raw, dropped_nan);
}

}  // namespace omnimapper::registration
