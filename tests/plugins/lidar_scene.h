// A synthetic street for lidar tests: a ground plane and axis-aligned
// buildings and poles on both sides. scanFrom() samples a fresh random set of
// surface points visible within range for every scan (no two scans share a
// point, as with a real lidar), adds Gaussian range noise and returns them in
// the sensor frame. Deterministic for a seed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace omnimapper::test {

struct Box {
  Eigen::Vector3d lo, hi;
};

class LidarScene {
 public:
  explicit LidarScene(unsigned seed = 7) : rng_(seed) {
    // Buildings every ~12 m on both sides of a road along x, set back by
    // varying amounts, and thin poles near the kerb: structure in x, y and z.
    for (int i = -4; i < 20; ++i) {
      const double x0 = 12.0 * i;
      const double left = 9.0 + 2.0 * std::sin(1.3 * i);
      const double right = -9.0 - 2.0 * std::cos(0.7 * i);
      boxes_.push_back({{x0, left, 0.0}, {x0 + 9.0, left + 6.0, 8.0 + 3.0 * std::sin(i)}});
      boxes_.push_back({{x0 + 3.0, right - 6.0, 0.0}, {x0 + 10.0, right, 6.0 + 2.0 * std::cos(i)}});
      boxes_.push_back({{x0 + 5.0, 5.5, 0.0}, {x0 + 5.3, 5.8, 4.0}});
      boxes_.push_back({{x0 + 1.0, -5.8, 0.0}, {x0 + 1.3, -5.5, 4.0}});
    }
  }

  /// About `n` points seen from T_world_sensor within `range` m, sensor frame.
  std::vector<Eigen::Vector3d> scanFrom(const Eigen::Isometry3d& T_world_sensor, std::size_t n,
                                        double range, double noise_sigma) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // A unit normal scaled by sigma: the same draws as N(0, sigma), and valid
    // for sigma = 0 (std::normal_distribution requires sigma > 0; libstdc++'s
    // assertions abort on it, as in the ASan + UBSan build).
    std::normal_distribution<double> g(0.0, 1.0);
    const Eigen::Vector3d c = T_world_sensor.translation();
    std::vector<Eigen::Vector3d> out;
    out.reserve(n);
    const Eigen::Isometry3d T_sensor_world = T_world_sensor.inverse();
    // Ground: a disc around the sensor; faces: area-weighted random samples.
    const std::size_t n_ground = n / 4;
    for (std::size_t k = 0; k < n_ground; ++k) {
      const double r = range * std::sqrt(u(rng_)), a = 2.0 * M_PI * u(rng_);
      out.push_back(T_sensor_world *
                    Eigen::Vector3d(c.x() + r * std::cos(a), c.y() + r * std::sin(a), 0.0));
    }
    std::vector<std::pair<int, int>> faces;  // (box, face)
    std::vector<double> area;
    for (int b = 0; b < static_cast<int>(boxes_.size()); ++b) {
      const Box& B = boxes_[b];
      const Eigen::Vector3d mid = 0.5 * (B.lo + B.hi);
      if ((mid - c).head<2>().norm() > range + 10.0) continue;
      const Eigen::Vector3d d = B.hi - B.lo;
      const double a[4] = {d.y() * d.z(), d.y() * d.z(), d.x() * d.z(), d.x() * d.z()};
      for (int f = 0; f < 4; ++f) {
        faces.emplace_back(b, f);
        area.push_back(a[f]);
      }
    }
    if (faces.empty()) return out;
    std::discrete_distribution<std::size_t> pick(area.begin(), area.end());
    while (out.size() < n) {
      const auto [b, f] = faces[pick(rng_)];
      const Box& B = boxes_[b];
      Eigen::Vector3d p(B.lo.x() + u(rng_) * (B.hi.x() - B.lo.x()),
                        B.lo.y() + u(rng_) * (B.hi.y() - B.lo.y()),
                        B.lo.z() + u(rng_) * (B.hi.z() - B.lo.z()));
      if (f == 0) p.x() = B.lo.x();
      if (f == 1) p.x() = B.hi.x();
      if (f == 2) p.y() = B.lo.y();
      if (f == 3) p.y() = B.hi.y();
      const Eigen::Vector3d ray = p - c;
      if (ray.norm() > range) continue;
      // Only faces turned towards the sensor are seen.
      const Eigen::Vector3d normals[4] = {-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX(),
                                          -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY()};
      const Eigen::Vector3d& normal = normals[f];
      if (normal.dot(ray) >= 0.0) continue;
      const Eigen::Vector3d noisy = p + ray.normalized() * (noise_sigma * g(rng_));
      out.push_back(T_sensor_world * noisy);
    }
    return out;
  }

  /// A drive along the road: 1 m per scan with a gentle S-curve in yaw and
  /// a little pitch, sensor 1.7 m above the ground.
  static std::vector<Eigen::Isometry3d> drive(int scans) {
    std::vector<Eigen::Isometry3d> poses;
    double x = 0.0, y = 0.0, yaw = 0.0;
    for (int k = 0; k < scans; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(0.01 * std::sin(0.3 * k), Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
      T.translation() = Eigen::Vector3d(x, y, 1.7);
      poses.push_back(T);
      yaw = 0.15 * std::sin(0.12 * k);
      x += std::cos(yaw);
      y += std::sin(yaw);
    }
    return poses;
  }

 private:
  std::vector<Box> boxes_;
  std::mt19937 rng_;
};

}  // namespace omnimapper::test
