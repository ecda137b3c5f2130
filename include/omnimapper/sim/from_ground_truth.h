// simulateFromGroundTruth(): sensors derived from a real dataset's ground
// truth (`omnimapper simulate --from-ground-truth FILE`), so real IMU data can
// be fused with GNSS-like fixes or odometry of known noise. Written as one
// csv_log folder (docs/plugins/csv_log.md), at the ground truth's own stamps:
//   gnss.csv      t_ns, x, y, z, sigma   -- the position of the ground-truth
//                                           frame plus N(0, sigma^2) per axis,
//                                           at the first stamp and then the
//                                           first stamp at or after each
//                                           1/gnss_rate_hz step
//   odometry.csv  t_ns, x, y, z, qx, qy, qz, qw -- T_odom_body at every
//                                           ground-truth stamp: the
//                                           ground-truth increments with a
//                                           random walk in distance
//   ground_truth.tum                        the ground truth (stamps kept)
// Frames: the ground truth's world and body frames (metres, its own units).
// Deterministic: the same options and seed give the same files.
//
// Errors (Status): an unreadable ground truth (file and line, from
// io::readTrajectory), fewer than two poses, no sensor, options out of range,
// an unwritable folder. No shared state.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"

namespace omnimapper::sim {

struct FromGroundTruthOptions {
  std::filesystem::path ground_truth;  ///< any io::readTrajectory format (tum, euroc, kitti...)
  std::vector<std::string> sensors;    ///< subset of {"gnss", "odometry"}, at least one
  std::uint64_t seed = 1;
  double gnss_rate_hz = 1.0;  ///< (0, 1000]
  double gnss_sigma = 0.5;    ///< m, per axis; [0, 1000]
  /// Odometry random walk: sigma after one metre (m / sqrt(m), rad / sqrt(m)). [0, 10]
  double odometry_translation_sigma = 0.02;
  double odometry_rotation_sigma = 0.002;
  /// Only the first duration_s seconds of the ground truth; 0: all. [0, 1e7]
  double duration_s = 0.0;

  core::Status validate() const;
};

struct FromGroundTruthSummary {
  std::size_t ground_truth_poses = 0;
  std::size_t gnss_fixes = 0;
  std::size_t odometry_samples = 0;
  double duration_s = 0.0;
  std::vector<std::string> lines;  ///< one per written file, for the CLI
};

core::Result<FromGroundTruthSummary> simulateFromGroundTruth(const FromGroundTruthOptions& options,
                                                             const std::filesystem::path& out_dir);

}  // namespace omnimapper::sim
