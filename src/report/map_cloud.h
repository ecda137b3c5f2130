// Reading the point-cloud map of a run folder for the report's top view
// (private to the report). OmniMapper's pointcloud_map output writes binary
// PCD and binary little-endian PLY; this reads those and the other plain
// encodings (ASCII PCD and PLY, big-endian PLY) without PCL, so the run
// report -- written at the end of every run -- keeps PCL (and the ~60 VTK
// and other libraries it loads) out of the `omnimapper` program.
//
// Threads: a pure function of the file.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::report::detail {

/// The finite x, y, z of every point (vertex) of a .pcd or .ply file, in the
/// file's frame and units. Other fields and elements are skipped. Errors name
/// the file: unreadable; not a PCD/PLY header; no x, y or z field; a
/// binary_compressed PCD (LZF; PCL writes it, OmniMapper never does); a
/// declared point count the file's bytes cannot hold; a malformed ASCII value.
core::Result<std::vector<Eigen::Vector3d>> readMapCloud(const std::filesystem::path& path);

}  // namespace omnimapper::report::detail
