// Sensor models. Noise draws happen in a fixed order per measurement (and a
// draw is made even when its sigma is 0), so the random stream, and with it
// every later measurement, does not depend on which noise terms are enabled.
#include "omnimapper/sim/sensor_models.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace omnimapper::sim {

namespace {

std::uint64_t splitmix64(std::uint64_t* x) {
  // Steele, Lea & Flood, "Fast splittable pseudorandom number generators" (2014).
  std::uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

// Hash of a cell index for the procedural texture (deterministic, integer only).
double cellValue(std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t x = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL ^
                    static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ULL;
  return static_cast<double>(splitmix64(&x) >> 11) * 0x1.0p-53;
}

double texture(const Eigen::Vector3d& p, double period) {
  // Two octaves of cell noise: cells of the material's period and a third of it.
  // The offset keeps cell borders off the round coordinates the walls stand on.
  auto octave = [&](double s) {
    return cellValue(static_cast<std::int64_t>(std::floor(p.x() / s + 0.37)),
                     static_cast<std::int64_t>(std::floor(p.y() / s + 0.19)),
                     static_cast<std::int64_t>(std::floor(p.z() / s + 0.11)));
  };
  return 0.65 * octave(period) + 0.35 * octave(period / 3.0);
}

}  // namespace

Rng::Rng(std::uint64_t seed, const std::string& stream) {
  // FNV-1a of the stream name mixed into the seed.
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char ch : stream) {
    h ^= ch;
    h *= 0x100000001B3ULL;
  }
  std::uint64_t x = seed ^ h;
  for (auto& s : s_) {
    s = splitmix64(&x);
  }
}

std::uint64_t Rng::next() {
  // xoshiro256** (Blackman & Vigna 2018).
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::normal(double sigma) {
  // Box-Muller, one normal per call (two uniforms), so the draw count is fixed.
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  return sigma * z;
}

std::vector<OdometrySample> simulateOdometry(const GroundTruth& gt, const OdometryOptions& o,
                                             const std::vector<double>& times, Rng* rng) {
  std::vector<OdometrySample> out;
  if (times.empty()) {
    return out;
  }
  out.reserve(times.size());
  OdometrySample first;
  first.t = times[0];
  first.pose = gt.planePose(times[0]);
  out.push_back(first);
  core::Pose2 prev_true = first.pose;
  for (std::size_t k = 1; k < times.size(); ++k) {
    const double dt = times[k] - times[k - 1];
    const core::Pose2 now_true = gt.planePose(times[k]);
    const core::Pose2::Tangent xi = prev_true.between(now_true).Log();
    const double n_v = rng->normal(o.speed_sigma);
    const double n_w = rng->normal(o.yaw_rate_sigma);
    core::Pose2::Tangent xm;
    xm.x() = (1.0 + o.scale_error) * xi.x() + dt * n_v;
    xm.y() = (1.0 + o.scale_error) * xi.y();
    xm.z() = xi.z() + dt * (o.yaw_rate_bias + n_w);
    OdometrySample s;
    s.t = times[k];
    s.pose = out.back().pose * core::Pose2::Exp(xm);
    s.step_distance = xm.x();
    s.step_yaw = xm.z();
    s.speed = dt > 0.0 ? xm.x() / dt : 0.0;
    s.yaw_rate = dt > 0.0 ? xm.z() / dt : 0.0;
    out.push_back(s);
    prev_true = now_true;
  }
  return out;
}

std::vector<double> simulateLaser2d(const World& world, const core::Pose3& T_world_laser,
                                    const Laser2dOptions& o, Rng* rng) {
  std::vector<double> ranges(kLaserBeams, o.max_range);
  const Eigen::Matrix3d R = T_world_laser.rotationMatrix();
  for (int i = 0; i < kLaserBeams; ++i) {
    const double a = kLaserFirstAngle + kLaserAngleStep * i;
    const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const auto hit = world.raycast(T_world_laser.translation(), d, o.max_range);
    const double u = rng->uniform();
    const double u_short = rng->uniform();
    const double n = rng->normal(o.range_sigma);
    const double truth = hit ? hit->range : o.max_range;
    if (u < o.outlier_fraction) {
      ranges[i] = u_short * truth;  // a short spurious return (a person, dust, a reflection)
    } else if (hit) {
      ranges[i] = std::clamp(truth + n, 0.0, o.max_range);
    }
  }
  return ranges;
}

std::vector<LidarPoint> simulateLidar3d(const World& world, const core::Pose3& T_world_lidar,
                                        const Lidar3dOptions& o, Rng* rng) {
  std::vector<LidarPoint> points;
  const int columns = static_cast<int>(std::lround(360.0 / o.azimuth_step_deg));
  points.reserve(static_cast<std::size_t>(columns) * kVlpRings / 2);
  const Eigen::Matrix3d R = T_world_lidar.rotationMatrix();
  double cos_el[kVlpRings], sin_el[kVlpRings];
  for (int r = 0; r < kVlpRings; ++r) {
    const double el = (-15.0 + 2.0 * r) * M_PI / 180.0;
    cos_el[r] = std::cos(el);
    sin_el[r] = std::sin(el);
  }
  for (int c = 0; c < columns; ++c) {
    const double az = c * o.azimuth_step_deg * M_PI / 180.0;
    const double ca = std::cos(az), sa = std::sin(az);
    for (int r = 0; r < kVlpRings; ++r) {
      const Eigen::Vector3d ds(cos_el[r] * ca, cos_el[r] * sa, sin_el[r]);
      const Eigen::Vector3d dw = R * ds;
      const auto hit = world.raycast(T_world_lidar.translation(), dw, o.max_range + 1.0);
      const double n = rng->normal(o.range_sigma);
      if (!hit) {
        continue;
      }
      const double range = hit->range + n;
      if (range < o.min_range || range > o.max_range) {
        continue;
      }
      const double refl = world.materials()[static_cast<std::size_t>(hit->material)].reflectivity;
      const double intensity = 255.0 * refl * std::abs(hit->normal.dot(dw));
      points.push_back({static_cast<float>(range * ds.x()), static_cast<float>(range * ds.y()),
                        static_cast<float>(range * ds.z()), static_cast<float>(intensity)});
    }
  }
  return points;
}

CameraIntrinsics CameraIntrinsics::freiburg1(int width, int height) {
  CameraIntrinsics k;
  const double sx = width / 640.0, sy = height / 480.0;
  k.fx *= sx;
  k.cx *= sx;
  k.fy *= sy;
  k.cy *= sy;
  k.width = width;
  k.height = height;
  return k;
}

core::Pose3 cameraMount(const RgbdOptions& o) {
  // Columns: the optical x, y, z axes in the base frame (x right = -base y,
  // y down = -base z, z forward = base x), then the downward pitch about base y.
  Eigen::Matrix3d R_base_opt;
  R_base_opt << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d pitch =
      Eigen::AngleAxisd(o.mount_pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  return core::Pose3(Eigen::Matrix3d(pitch * R_base_opt),
                     Eigen::Vector3d(o.mount_x, o.mount_y, o.mount_z));
}

std::vector<float> renderDepth(const World& world, const core::Pose3& T_wc,
                               const CameraIntrinsics& k, double max_range) {
  std::vector<float> depth(static_cast<std::size_t>(k.width) * k.height, 0.0f);
  const Eigen::Matrix3d R = T_wc.rotationMatrix();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d dc = ray.normalized();
      const auto hit = world.raycast(T_wc.translation(), R * dc, max_range);
      if (hit) {
        depth[static_cast<std::size_t>(v) * k.width + u] = static_cast<float>(hit->range * dc.z());
      }
    }
  }
  return depth;
}

std::vector<std::uint8_t> renderColour(const World& world, const core::Pose3& T_wc,
                                       const CameraIntrinsics& k) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(k.width) * k.height * 3, 0);
  const Eigen::Matrix3d R = T_wc.rotationMatrix();
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d dw =
          R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0).normalized();
      Eigen::Vector3d c;
      const auto hit = world.raycast(T_wc.translation(), dw, 500.0);
      if (hit) {
        // Lambert shading with an ambient term, times the material texture.
        const Material& m = world.materials()[static_cast<std::size_t>(hit->material)];
        const double shade = 0.35 + 0.65 * std::abs(hit->normal.dot(light));
        const double tex =
            1.0 + m.texture_contrast * (2.0 * texture(hit->point, m.texture_period) - 1.0);
        c = m.albedo * shade * tex;
      } else {
        const double up = std::max(0.0, dw.z());
        c = Eigen::Vector3d(0.55, 0.70, 0.92) * (0.8 + 0.2 * up);  // sky
      }
      const std::size_t i = (static_cast<std::size_t>(v) * k.width + u) * 3;
      for (int ch = 0; ch < 3; ++ch) {
        rgb[i + ch] = static_cast<std::uint8_t>(std::lround(std::clamp(c[ch], 0.0, 1.0) * 255.0));
      }
    }
  }
  return rgb;
}

}  // namespace omnimapper::sim
