// Reading point clouds for registration: KITTI Velodyne .bin (our reader) and
// PCD / PLY (PCL, inside cloud_io.cpp only).
#pragma once

#include <filesystem>
#include <memory>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/registration/cloud.h"

namespace omnimapper::registration {

/// A KITTI odometry Velodyne scan: float32 little-endian x, y, z, reflectance
/// per point (16 bytes), Velodyne frame (x forward, y left, z up), metres.
/// The cloud is unorganised with intensity = reflectance; non-finite points
/// are kept (callers filter). Errors name the file: missing / unreadable, or
/// a size that is not a multiple of 16 bytes.
core::Result<std::shared_ptr<const core::PointCloud>> readKittiBin(
    const std::filesystem::path& path);

/// The finite points of a cloud file, chosen by extension: .bin (KITTI), .pcd
/// or .ply (PCL; fields x, y, z). `*dropped_nan` receives the number of
/// non-finite points dropped. Errors name the file (unknown extension,
/// unreadable, no x/y/z). An empty result is not an error here (checkCloud).
core::Result<Points> readCloudFile(const std::filesystem::path& path,
                                   std::size_t* dropped_nan = nullptr);

}  // namespace omnimapper::registration
