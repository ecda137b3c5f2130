// The sensor models of the simulator: each turns the ground truth (and the
// world, for range and image sensors) into one noisy measurement. They are
// pure functions of their inputs and of the random stream passed in, so the
// writers (simulator.h) decide the sampling and the file formats.
//
// Units: SI, radians; times are seconds since the trajectory start.
// Frames: T_world_x names the frame; sensor outputs are in their sensor frame.
// Thread-safety: free functions; a Rng must not be shared between threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/sim/ground_truth.h"
#include "omnimapper/sim/sim_config.h"
#include "omnimapper/sim/world.h"

namespace omnimapper::sim {

/// A seeded random stream, platform-independent (SplitMix64 seeding of
/// xoshiro256**, Box-Muller normals), so a seed gives the same numbers
/// with any standard library.
class Rng {
 public:
  /// The stream for (seed, name): independent streams per sensor, so adding
  /// a sensor does not change the noise of another.
  Rng(std::uint64_t seed, const std::string& stream);
  std::uint64_t next();
  double uniform();                   ///< in [0, 1)
  double normal(double sigma = 1.0);  ///< N(0, sigma^2); 0 when sigma == 0 (no draw skipped)

 private:
  std::uint64_t s_[4];
};

/// One odometry reading: the integrated pose and the measured twist of the
/// step that ended at t.
struct OdometrySample {
  double t = 0.0;
  core::Pose2 pose;            ///< odometry pose in the plane frame (starts at the true pose)
  double speed = 0.0;          ///< measured forward speed of the last step (m/s)
  double yaw_rate = 0.0;       ///< measured yaw rate of the last step (rad/s)
  double step_distance = 0.0;  ///< measured forward distance of the last step (m)
  double step_yaw = 0.0;       ///< measured heading change of the last step (rad)
};

/// Odometry at the given times (increasing, the first one gives the initial
/// pose). Per step of length dt the true relative motion D = P(t_k)^-1 P(t_k+1)
/// has twist xi = Log(D); the measured step is Exp(xi') with
///   xi'_x = (1 + scale_error) xi_x + dt n_v,  xi'_y = (1 + scale_error) xi_y,
///   xi'_theta = xi_theta + dt (yaw_rate_bias + n_w),
/// n_v ~ N(0, speed_sigma^2), n_w ~ N(0, yaw_rate_sigma^2). Noise off gives P exactly.
std::vector<OdometrySample> simulateOdometry(const GroundTruth& gt, const OdometryOptions& o,
                                             const std::vector<double>& times, Rng* rng);

/// 361 ranges, beam i at angle -90 deg + 0.5 deg * i (counter-clockwise) in
/// the laser frame's x-y plane. No return -> exactly max_range. Noise:
/// with probability outlier_fraction a uniform range in [0, true range),
/// otherwise true + N(0, range_sigma^2), clipped to [0, max_range].
std::vector<double> simulateLaser2d(const World& world, const core::Pose3& T_world_laser,
                                    const Laser2dOptions& o, Rng* rng);
constexpr int kLaserBeams = 361;
constexpr double kLaserFirstAngle = -M_PI / 2;
constexpr double kLaserAngleStep = M_PI / 360.0;

/// A point of a 3D scan in the sensor frame.
struct LidarPoint {
  float x, y, z, intensity;
};
/// VLP-16: 16 rings at elevations -15, -13, ..., +15 deg, azimuths from 0 in
/// azimuth_step_deg steps (counter-clockwise from the sensor x axis), all
/// from the pose at the scan stamp (no motion distortion). Beams without a
/// return in [min_range, max_range] are omitted. Intensity in [0, 255]:
/// 255 * reflectivity * |cos(incidence)|.
std::vector<LidarPoint> simulateLidar3d(const World& world, const core::Pose3& T_world_lidar,
                                        const Lidar3dOptions& o, Rng* rng);
constexpr int kVlpRings = 16;

/// Pinhole intrinsics (pixels).
struct CameraIntrinsics {
  double fx = 517.3, fy = 516.5, cx = 318.6, cy = 255.3;
  int width = 640, height = 480;
  /// TUM freiburg1 scaled by width / 640 and height / 480.
  static CameraIntrinsics freiburg1(int width, int height);
};

/// T_base_camera of the optical frame (z forward, x right, y down) for a
/// camera at (mount_x, mount_y, mount_z) looking along base x, tilted down
/// by mount_pitch_deg.
core::Pose3 cameraMount(const RgbdOptions& o);

/// Depth (z along the optical axis, metres; 0 = no valid return) of every
/// pixel, row-major, rendered at the pixel centres, before noise.
std::vector<float> renderDepth(const World& world, const core::Pose3& T_world_camera,
                               const CameraIntrinsics& k, double max_range);
/// 8-bit RGB (row-major, 3 bytes per pixel) shaded by the surface normal and
/// a procedural texture of the material.
std::vector<std::uint8_t> renderColour(const World& world, const core::Pose3& T_world_camera,
                                       const CameraIntrinsics& k);

}  // namespace omnimapper::sim
