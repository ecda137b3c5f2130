// A small planar odometry + GPS dataset with ground truth, written in the
// csv_log format (odometry.csv t,x,y,theta; gps.csv t,x,y) for the run tests.
//
// Ground truth: the base drives at 1 m/s with a slowly varying yaw rate,
// starting at (2, -1, 0.5), integrated exactly at the odometry rate.
// Odometry (10 Hz): each true increment with a 2 % scale error, a 0.005 rad/s
// yaw-rate bias and white noise (0.01 m, 0.002 rad per step), integrated
// from the origin, so it drifts without bound. GPS (1 Hz, on the odometry
// stamps): true position plus N(0, sigma^2) per axis. Seeded: the same
// dataset every time.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::testing {

struct OdometryGpsDataset {
  std::map<core::Timestamp, core::Pose2> truth;  ///< T_world_base at every odometry stamp
  core::Pose2 start;                             ///< truth at t = 0
  std::size_t gps_fixes = 0;
};

struct OdometryGpsSpec {
  double duration_s = 120.0;
  int odometry_hz = 10;
  int gps_every = 10;  ///< one fix every N odometry samples (1 Hz at 10 Hz)
  double gps_sigma = 0.5;
  double scale_error = 0.02;
  double yaw_rate_bias = 0.005;
  double step_sigma_xy = 0.01;
  double step_sigma_theta = 0.002;
  unsigned seed = 42;
};

/// Writes odometry.csv and gps.csv into `folder` (created) and returns the truth.
inline OdometryGpsDataset writeOdometryGpsDataset(const std::filesystem::path& folder,
                                                  const OdometryGpsSpec& spec = {}) {
  std::filesystem::create_directories(folder);
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::ofstream odom(folder / "odometry.csv");
  std::ofstream gps(folder / "gps.csv");
  odom << "t,x,y,theta\n" << std::setprecision(17);
  gps << "t,x,y\n" << std::setprecision(17);

  OdometryGpsDataset out;
  out.start = core::Pose2(2.0, -1.0, 0.5);
  core::Pose2 gt = out.start;
  core::Pose2 od;  // odometry frame origin
  const double dt = 1.0 / spec.odometry_hz;
  const int steps = static_cast<int>(std::lround(spec.duration_s * spec.odometry_hz));
  for (int k = 0; k <= steps; ++k) {
    const core::Timestamp t = core::Timestamp::fromSeconds(k * dt);
    const double ts = static_cast<double>(k) * dt;
    out.truth[t] = gt;
    odom << ts << ',' << od.x() << ',' << od.y() << ',' << od.theta() << '\n';
    if (k % spec.gps_every == 0) {
      gps << ts << ',' << gt.x() + spec.gps_sigma * unit(rng) << ','
          << gt.y() + spec.gps_sigma * unit(rng) << '\n';
      ++out.gps_fixes;
    }
    // The true motion over [t, t + dt]: 1 m/s, yaw rate varying slowly.
    const double omega = 0.05 + 0.15 * std::sin(2.0 * M_PI * ts / 40.0);
    const core::Pose2 step = core::Pose2::Exp(Eigen::Vector3d(1.0 * dt, 0.0, omega * dt));
    gt = gt * step;
    const core::Pose2 measured(
        step.x() * (1.0 + spec.scale_error) + spec.step_sigma_xy * unit(rng),
        step.y() + spec.step_sigma_xy * unit(rng),
        step.theta() + spec.yaw_rate_bias * dt + spec.step_sigma_theta * unit(rng));
    od = od * measured;
  }
  return out;
}

/// A run config for that dataset: odometry alone (keyframes every second,
/// anchored at the true start) or odometry + GPS (the fixes anchor the map).
/// `extra` is appended verbatim (more top-level sections).
inline std::string odometryGpsConfig(const std::filesystem::path& dataset,
                                     const std::filesystem::path& output, bool with_gps,
                                     const core::Pose2& start, const std::string& extra = "") {
  std::ostringstream y;
  y << std::setprecision(17);
  y << "dataset:\n  type: csv_log\n  path: " << dataset.string() << "\n";
  y << "sensors:\n  - {id: odometry, frame: wheel_odom}\n"
    << "  - {id: gps, frame: gps_antenna, extrinsic: [0, 0, 0]}\n";
  y << "plugins:\n  - type: odometry\n    name: odom\n    sensors: [odometry]\n    params:\n"
    << "      translation_sigma_per_metre: 0.05\n      rotation_sigma_per_metre: 0.01\n"
    << "      rotation_sigma_per_radian: 0.02\n      rotation_sigma_per_second: 0.005\n";
  if (with_gps) {
    y << "  - type: gps\n    name: gps\n    sensors: [gps]\n    params: {sigma: 0.5}\n";
    y << "mapper:\n  dimension: 2\n  anchor: {mode: none}\n";
  } else {
    y << "      pose_period: 1.0\n";
    y << "mapper:\n  dimension: 2\n  initial_pose: [" << start.x() << ", " << start.y() << ", "
      << start.theta() << "]\n";
  }
  y << "backend: {mode: batch}\n";
  y << "output:\n  dir: " << output.string() << "\n  plugins:\n"
    << "    - {type: trajectory, name: trajectory, params: {formats: [tum, kitti]}}\n"
    << "    - {type: graph, name: graph}\n";
  y << "logging: {level: warn}\n";
  y << extra;
  return y.str();
}

}  // namespace omnimapper::testing
