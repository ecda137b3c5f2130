// A synthetic RGB-D scene for the loop-closure and mesh tests: the inside of
// an axis-aligned box whose walls carry a random block texture (8 cm squares
// of random grey, so ORB finds corners), rendered exactly (ray casting) into
// a colour + metric depth core::RgbdFrame from any camera pose
// (x right, y down, z forward). `seed` changes the texture: another seed is
// another place.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "camera_fixture.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/math/pose3.h"

namespace omnimapper::test {

inline core::CameraIntrinsics vgaIntrinsics() { return centredCamera(525.0, 640, 480); }

inline std::uint8_t blockGrey(std::int64_t i, std::int64_t j, int face, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 73856093ULL ^
                    static_cast<std::uint64_t>(j) * 19349669ULL ^
                    static_cast<std::uint64_t>(face + 7) * 83492791ULL ^ (seed * 2654435761ULL);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  return static_cast<std::uint8_t>(30 + h % 196);
}

/// The box [lo, hi] seen from T_world_cam with intrinsics `k`.
inline std::shared_ptr<core::RgbdFrame> renderBoxRoom(
    const core::Pose3& T_world_cam, std::uint32_t seed,
    const core::CameraIntrinsics& k = vgaIntrinsics(),
    const Eigen::Vector3d& lo = {-2.0, -1.5, -2.0}, const Eigen::Vector3d& hi = {2.0, 1.5, 3.0}) {
  auto f = std::make_shared<core::RgbdFrame>();
  f->intrinsics = k;
  f->depth.format = core::Image::Format::kDepth32f;
  f->depth.width = f->color.width = k.width;
  f->depth.height = f->color.height = k.height;
  f->color.format = core::Image::Format::kRgb8;
  f->depth.depth.assign(static_cast<std::size_t>(k.width) * k.height, 0.0f);
  f->color.bytes.assign(static_cast<std::size_t>(k.width) * k.height * 3, 0);
  const Eigen::Matrix3d R = T_world_cam.rotationMatrix();
  const Eigen::Vector3d o = T_world_cam.translation();
  const double block = 0.08;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d d = R * d_cam;
      double t = std::numeric_limits<double>::infinity();
      int face = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d(a)) < 1e-12) continue;
        const double bound = d(a) > 0.0 ? hi(a) : lo(a);
        const double ta = (bound - o(a)) / d(a);
        if (ta < t) {
          t = ta;
          face = 2 * a + (d(a) > 0.0 ? 1 : 0);
        }
      }
      const Eigen::Vector3d p = o + t * d;
      const int a = face / 2;
      const double c1 = p((a + 1) % 3), c2 = p((a + 2) % 3);
      const std::uint8_t g =
          blockGrey(static_cast<std::int64_t>(std::floor(c1 / block)),
                    static_cast<std::int64_t>(std::floor(c2 / block)), face, seed);
      const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
      f->depth.depth[i] = static_cast<float>(t);  // z along the optical axis: d_cam.z = 1
      f->color.bytes[3 * i] = g;
      f->color.bytes[3 * i + 1] = g;
      f->color.bytes[3 * i + 2] = g;
    }
  }
  return f;
}

}  // namespace omnimapper::test
