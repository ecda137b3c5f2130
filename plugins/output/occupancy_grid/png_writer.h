// A minimal PNG encoder for 8-bit greyscale images (private to the
// occupancy_grid plugin), so the plugin needs zlib and no image library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::plugins::detail {

/// The PNG file (bytes) of a width x height 8-bit greyscale image given
/// row-major, row 0 at the top. Error for an empty image, a pixel count that
/// is not width * height, or a zlib failure.
core::Result<std::string> encodePngGray8(std::uint32_t width, std::uint32_t height,
                                         const std::vector<std::uint8_t>& pixels);

}  // namespace omnimapper::plugins::detail
