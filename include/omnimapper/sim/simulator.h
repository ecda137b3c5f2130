// simulate(): builds the world and its ground-truth loop, runs the requested
// sensors and writes them in the formats of the real datasets, each in its
// own folder of `out_dir` (docs/simulator.md has the full layout):
//   carmen/    laser2d (+ odometry): sim.log, ground_truth.log, ground_truth.tum
//              (also written for odometry alone on office / corridor)
//   kaist/     the KAIST Urban layout: campus with any of lidar3d, imu, gps,
//              odometry; any world with imu or gps
//   pcd/       lidar3d: <stamp>.pcd, poses.txt, ground_truth.tum
//   tum_rgbd/  rgbd: rgb/, depth/, rgb.txt, depth.txt, groundtruth.txt,
//              accelerometer.txt, camera.yaml, ground_truth.tum
//   csv_log/   odometry + gps: odometry.csv, gps.csv, ground_truth.tum (the csv_log reader)
//   landmarks.csv  the world's point landmarks (id, x, y, z in the world frame)
//
// Every ground_truth.tum holds T_world_F of its folder's frame F (carmen:
// laser, kaist and csv_log: base/vehicle, pcd: lidar, tum_rgbd: camera) at
// the base rate time.gt_rate_hz and at every stamp of that folder's sensors.
// The output is a function of the config alone: the same config and seed give
// byte-identical files.
//
// Errors (Status): an invalid config, an unwritable folder. Not thread-safe
// with respect to the output folder; otherwise no shared state.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/sim/sim_config.h"

namespace omnimapper::sim {

struct SimSummary {
  double duration_s = 0.0;         ///< length of the trajectory
  double distance_m = 0.0;         ///< distance driven
  std::vector<std::string> lines;  ///< one line per written item, for the CLI
};

core::Result<SimSummary> simulate(const SimConfig& config, const std::filesystem::path& out_dir);

/// What `omnimapper simulate` prints: "simulated world 'W', sensors S, seed N,
/// noise scale K: T s, D m driven" and one indented line per written item,
/// prefixed with out_dir.
std::string formatSimReport(const SimConfig& config, const SimSummary& summary,
                            const std::filesystem::path& out_dir);

}  // namespace omnimapper::sim
