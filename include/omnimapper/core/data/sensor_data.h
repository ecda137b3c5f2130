// Sensor data types: the RawData payloads dataset readers hand to plugins.
// Eigen and the standard library only, so every plugin can use them without
// pulling PCL or OpenCV into its headers; readers that parse with PCL or
// OpenCV convert in their .cpp files.
//
// Frames and units: every payload is in its sensor's frame (the sensor id of
// the Element; SensorFrames maps it to the base). Metres, radians, seconds,
// SI units throughout. Immutable once built (readers fill them, then hand out
// shared_ptr<const T>); safe to read from any thread.
//
// Numeric logs (odometry x/y/theta, GPS x/y/z, encoder ticks...) use
// io::NumericRecord instead: named columns, no fixed layout.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/math/pose2.h"

namespace omnimapper::core {

/// One planar laser scan (CARMEN FLASER/RLASER/ROBOTLASER1, a simulated 2D
/// laser). Beam i points at angle start_angle + i * angle_increment in the
/// sensor's x-y plane (counter-clockwise from the sensor's x axis).
/// A beam without a return has range >= max_range, a non-finite range or a
/// range < min_range; valid(i) tells.
struct LaserScan : RawData {
  double start_angle = 0.0;      ///< rad, angle of beam 0
  double angle_increment = 0.0;  ///< rad between consecutive beams (> 0)
  double min_range = 0.0;        ///< m; shorter readings are invalid
  double max_range = 0.0;        ///< m; readings at or beyond are "no return"
  std::vector<float> ranges;     ///< m, one per beam
  /// The odometry pose the log stored with the scan (CARMEN's odom_x/y/theta),
  /// in the odometry frame, when the format has one.
  std::optional<Pose2> odometry_pose;
  /// The laser pose the log stored with the scan (CARMEN's x/y/theta), when present.
  std::optional<Pose2> laser_pose;

  bool valid(std::size_t i) const {
    const float r = ranges[i];
    return std::isfinite(r) && r >= min_range && r < max_range;
  }
  double angle(std::size_t i) const { return start_angle + static_cast<double>(i) * angle_increment; }
  std::size_t numValid() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < ranges.size(); ++i) n += valid(i) ? 1 : 0;
    return n;
  }
  /// The valid returns as points in the sensor frame (x forward, y left).
  std::vector<Eigen::Vector2d> points() const {
    std::vector<Eigen::Vector2d> out;
    out.reserve(ranges.size());
    for (std::size_t i = 0; i < ranges.size(); ++i) {
      if (!valid(i)) continue;
      const double a = angle(i);
      out.emplace_back(ranges[i] * std::cos(a), ranges[i] * std::sin(a));
    }
    return out;
  }
  std::size_t byteSize() const override {
    return sizeof(*this) + ranges.capacity() * sizeof(float);
  }
};

/// A 3D point cloud (lidar scan, PCD file, depth image back-projection).
/// Unorganised when height == 1 (width == size()); organised (row-major
/// width x height, e.g. one point per depth pixel) otherwise, with invalid
/// points set to NaN so pixel indexing stays intact.
struct PointCloud : RawData {
  std::vector<Eigen::Vector3f> points;  ///< m, sensor frame
  std::vector<float> intensity;         ///< empty or one per point
  std::vector<std::uint32_t> rgb;       ///< empty or one per point, 0x00RRGGBB
  std::uint32_t width = 0;
  std::uint32_t height = 1;

  std::size_t size() const { return points.size(); }
  bool organized() const { return height > 1; }
  bool hasIntensity() const { return !intensity.empty(); }
  bool hasColor() const { return !rgb.empty(); }
  std::size_t byteSize() const override {
    return sizeof(*this) + points.capacity() * sizeof(Eigen::Vector3f) +
           intensity.capacity() * sizeof(float) + rgb.capacity() * sizeof(std::uint32_t);
  }
};

/// Pinhole intrinsics (pixels) without distortion, as the TUM RGB-D
/// benchmark's registered depth uses them.
struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::uint32_t width = 0, height = 0;
};

/// An image: 8-bit colour (RGB order, 3 bytes per pixel), 8-bit grey, or
/// depth in metres (float, NaN or 0 for "no depth"). Row-major, no padding.
struct Image : RawData {
  enum class Format { kRgb8, kGray8, kDepth32f };
  Format format = Format::kRgb8;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> bytes;  ///< kRgb8 / kGray8
  std::vector<float> depth;         ///< kDepth32f, metres

  std::size_t byteSize() const override {
    return sizeof(*this) + bytes.capacity() + depth.capacity() * sizeof(float);
  }
};

/// An associated colour + depth pair (TUM RGB-D's rgb.txt/depth.txt matched
/// by nearest stamp) with its intrinsics and, when the reader is asked to,
/// the organised cloud back-projected from depth (coloured when colour is
/// registered to depth). The element stamp is the depth image's.
struct RgbdFrame : RawData {
  Image color;  ///< kRgb8; may be empty (width 0) for depth-only data
  Image depth;  ///< kDepth32f, metres
  CameraIntrinsics intrinsics;
  Timestamp color_stamp;  ///< stamp of the colour image
  std::optional<PointCloud> cloud;

  std::size_t byteSize() const override {
    return sizeof(*this) + color.byteSize() + depth.byteSize() + (cloud ? cloud->byteSize() : 0);
  }
};

/// One inertial sample in the IMU frame. Orientation-only devices (KAIST's
/// old 8-column xsens file) leave gyro/accel unset.
struct ImuSample : RawData {
  std::optional<Eigen::Vector3d> angular_velocity;     ///< rad/s
  std::optional<Eigen::Vector3d> linear_acceleration;  ///< m/s^2, includes gravity
  /// q_world_imu as (x, y, z, w), when the device reports one.
  std::optional<Eigen::Vector4d> orientation_xyzw;

  std::size_t byteSize() const override { return sizeof(*this); }
};

}  // namespace omnimapper::core
