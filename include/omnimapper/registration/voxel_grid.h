// Voxel-grid downsampling: one point per occupied cubic voxel.
#pragma once

#include "omnimapper/registration/cloud.h"

namespace omnimapper::registration {

/// The centroid of the points in each occupied voxel of edge `voxel_size`
/// (metres, > 0; voxels are aligned to the origin of the points' frame:
/// voxel index = floor(p / voxel_size)). Output order is the order in which
/// voxels are first hit, so the result is deterministic for a given input.
/// `voxel_size` <= 0 or non-finite returns the input unchanged. Non-finite
/// points must have been removed (finitePoints). Single-threaded, O(N).
Points voxelDownsample(const Points& points, double voxel_size);

}  // namespace omnimapper::registration
