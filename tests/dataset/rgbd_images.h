// Synthetic RGB-D frames for the RGB-D reader tests (tum_rgbd, seven_scenes,
// redwood): small images with a known value at every pixel, written with
// OpenCV, so a test can check each decoded pixel. Tests including this link
// opencv_core and opencv_imgcodecs.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace omnimapper::testing {

/// Default image size of the fixtures (pixels).
constexpr int kImageWidth = 8, kImageHeight = 6;

/// Colour image of frame k: pixel (u, v) = RGB (10 k + u, 20 + v, 200 - k), stored BGR.
inline cv::Mat colorImage(int k, int w = kImageWidth, int h = kImageHeight) {
  cv::Mat m(h, w, CV_8UC3);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) m.at<cv::Vec3b>(v, u) = cv::Vec3b(200 - k, 20 + v, 10 * k + u);
  }
  return m;
}

/// Raw 16-bit depth of frame k at pixel (u, v): 1000 (k + 1) + 10 v + u, and 0
/// (no depth) at (0, 0).
inline std::uint16_t depthValue(int k, int u, int v) {
  return (u == 0 && v == 0) ? 0 : static_cast<std::uint16_t>(1000 * (k + 1) + 10 * v + u);
}

/// Depth image of frame k (CV_16UC1, depthValue at every pixel).
inline cv::Mat depthImage(int k, int w = kImageWidth, int h = kImageHeight) {
  cv::Mat m(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) m.at<std::uint16_t>(v, u) = depthValue(k, u, v);
  }
  return m;
}

/// Writes `image` to `path` (format from the extension), failing the test when it cannot.
inline void writeImage(const std::filesystem::path& path, const cv::Mat& image) {
  ASSERT_TRUE(cv::imwrite(path.string(), image)) << path;
}

inline void writeColor(const std::filesystem::path& path, int k, int w = kImageWidth,
                       int h = kImageHeight) {
  writeImage(path, colorImage(k, w, h));
}

}  // namespace omnimapper::testing
