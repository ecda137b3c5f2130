// Private to src/sim: what every dataset writer shares (the scaled config, the
// scenario, the ground truth, the clock) and the small formatting helpers.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/sim/ground_truth.h"
#include "omnimapper/sim/scenario.h"
#include "omnimapper/sim/sensor_models.h"
#include "omnimapper/sim/sim_config.h"

namespace omnimapper::sim::detail {

/// Stamps are kept as microseconds since the trajectory start, so every
/// format (seconds with 6 decimals, or nanoseconds) prints them exactly.
using Micros = std::int64_t;

struct SimContext {
  SimConfig cfg;  // noise already scaled
  Scenario scenario;
  GroundTruth gt;
  Micros start_us = 0;  // Unix time of t = 0
  std::vector<std::string>* summary = nullptr;
  // The 3D scans, computed once and shared by kaist/ and pcd/ (same points in both).
  std::vector<Micros> lidar_stamps;
  std::vector<std::vector<LidarPoint>> lidar_scans;

  double seconds(Micros rel) const { return static_cast<double>(rel) * 1e-6; }
  /// "1600000000.123456"
  std::string unixSeconds(Micros rel) const;
  /// Unix nanoseconds.
  std::int64_t unixNanos(Micros rel) const { return (start_us + rel) * 1000; }
  /// Stamps k / rate (rounded to the microsecond) + offset within [0, duration].
  std::vector<Micros> stamps(double rate_hz, Micros offset = 0) const;
  std::vector<double> times(const std::vector<Micros>& stamps) const;
};

/// printf into a std::string.
void appendf(std::string* out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));

/// ground_truth.tum for frame F: T_world_base(t) * T_base_F at the base rate and at `extra` stamps.
core::Status writeGroundTruthTum(const SimContext& ctx, const std::filesystem::path& path,
                                 const core::Pose3& T_base_F, const std::vector<Micros>& extra,
                                 bool in_plane_frame = false);

core::Status makeDirs(const std::filesystem::path& dir);

core::Status writeCarmen(const SimContext& ctx, const std::filesystem::path& dir);
core::Status writeKaist(const SimContext& ctx, const std::filesystem::path& dir);
core::Status writePcd(const SimContext& ctx, const std::filesystem::path& dir);
core::Status writeTumRgbd(const SimContext& ctx, const std::filesystem::path& dir);
core::Status writeCsvLog(const SimContext& ctx, const std::filesystem::path& dir);

/// The planar pose in the plane frame lifted to T_world_base.
core::Pose3 liftToWorld(const SimContext& ctx, const core::Pose2& plane_pose);

/// T_base_lidar of the config.
core::Pose3 lidarMount(const Lidar3dOptions& o);

/// Fills ctx->lidar_stamps / lidar_scans: the scan stamps at rate_hz, thinned
/// evenly to max_scans, and one simulated scan per stamp.
void simulateLidarScans(SimContext* ctx);

}  // namespace omnimapper::sim::detail
