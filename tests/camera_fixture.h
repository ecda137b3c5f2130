// Pinhole cameras for the RGB-D tests that render synthetic frames.
#pragma once

#include <cstdint>

#include "omnimapper/core/data/sensor_data.h"

namespace omnimapper::test {

/// A `width` x `height` pixel pinhole camera with focal length `f` (pixels, fx = fy)
/// and the principal point at the image centre, ((width - 1) / 2, (height - 1) / 2)
/// in the pixel-centre convention the renderers and back-projection use.
inline core::CameraIntrinsics centredCamera(double f, std::uint32_t width, std::uint32_t height) {
  core::CameraIntrinsics k;
  k.fx = k.fy = f;
  k.cx = 0.5 * (static_cast<double>(width) - 1.0);
  k.cy = 0.5 * (static_cast<double>(height) - 1.0);
  k.width = width;
  k.height = height;
  return k;
}

}  // namespace omnimapper::test
