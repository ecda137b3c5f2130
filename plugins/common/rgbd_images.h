// The pixel copy the RGB-D readers share (private: included by reader .cpp
// files only): 8-bit RGB rows into core::Image kRgb8, 16-bit depth rows into
// metres (kDepth32f, NaN where there is no measurement). Plain pointers and
// row strides, so the header needs no OpenCV (the readers pass cv::Mat rows).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "omnimapper/core/data/sensor_data.h"

namespace omnimapper::plugins::detail {

/// A row-major image view: `row(v)` is the first element of row v.
template <typename T>
struct RowView {
  const std::uint8_t* data = nullptr;
  std::size_t step_bytes = 0;  ///< bytes from one row to the next
  const T* row(int v) const {
    return reinterpret_cast<const T*>(data + static_cast<std::size_t>(v) * step_bytes);
  }
};

/// Fills frame->color (w x h RGB, 3 bytes a pixel) and frame->depth (raw /
/// depth_scale metres). A raw 0 is "no depth"; so is 65535 when
/// `max_is_invalid` (7-Scenes, Redwood mark saturated pixels that way; TUM
/// does not).
inline void fillRgbdImages(RowView<std::uint8_t> rgb, RowView<std::uint16_t> depth, int w, int h,
                           double depth_scale, bool max_is_invalid, core::RgbdFrame* frame) {
  frame->color.format = core::Image::Format::kRgb8;
  frame->color.width = static_cast<std::uint32_t>(w);
  frame->color.height = static_cast<std::uint32_t>(h);
  frame->color.bytes.resize(static_cast<std::size_t>(w) * h * 3);
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* row = rgb.row(v);
    std::copy(row, row + 3 * w,
              frame->color.bytes.begin() + static_cast<std::ptrdiff_t>(v) * w * 3);
  }
  frame->depth.format = core::Image::Format::kDepth32f;
  frame->depth.width = static_cast<std::uint32_t>(w);
  frame->depth.height = static_cast<std::uint32_t>(h);
  frame->depth.depth.resize(static_cast<std::size_t>(w) * h);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v) {
    const std::uint16_t* row = depth.row(v);
    float* out = frame->depth.depth.data() + static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) {
      const bool invalid = row[u] == 0 || (max_is_invalid && row[u] == 65535);
      out[u] = invalid ? nan : static_cast<float>(row[u] / depth_scale);
    }
  }
}

}  // namespace omnimapper::plugins::detail
