// CARMEN log output (carmen/): the raw log with noisy odometry, the same log
// with the true poses (like the corrected logs of the Radish repository, so
// `omnimapper eval` can use it as ground truth), and ground_truth.tum.
//
// Message formats (CARMEN 0.7 logger):
//   PARAM name value ipc_timestamp hostname logger_timestamp
//   ODOM x y theta tv rv accel ipc_timestamp hostname logger_timestamp
//   FLASER n r1 .. rn x y theta odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp
// FLASER x y theta is the laser pose (odometry pose composed with the laser
// mount), odom_* the odometry pose of the base, both at the scan stamp.
#include <algorithm>
#include <cstdio>
#include <set>

#include "omnimapper/io/atomic_file.h"
#include "omnimapper/sim/sensor_models.h"
#include "sim_context.h"

namespace omnimapper::sim::detail {

namespace {

// The two logs written side by side: the raw one (noisy odometry, laser
// poses from it) and the true one (ground truth in the same fields).
struct CarmenLogs {
  std::string raw;
  std::string truth;
  std::size_t odom_lines = 0;
  std::size_t laser_lines = 0;

  void appendHeader(const SimConfig& c, const std::string& t0) {
    const std::string header =
        "# CARMEN log written by omnimapper simulate (synthetic data)\n# world " + c.world +
        ", seed " + std::to_string(c.seed) + "\n";
    raw = header + "# odometry: noisy wheel odometry; laser poses from odometry\n";
    truth = header + "# ground truth: ODOM and FLASER poses are the true poses\n";
    for (std::string* out : {&raw, &truth}) {
      appendf(out, "PARAM robot_front_laser_max %g %s sim %s\n", c.laser2d.max_range, t0.c_str(),
              t0.c_str());
      appendf(out, "PARAM laser_front_laser_resolution 0.5 %s sim %s\n", t0.c_str(), t0.c_str());
      appendf(out, "PARAM robot_frontlaser_offset %g %s sim %s\n", c.laser2d.mount_x, t0.c_str(),
              t0.c_str());
    }
  }

  void appendOdom(const OdometrySample& o, const core::Pose2& true_base, const Kinematics& kin,
                  const std::string& ts) {
    appendf(&raw, "ODOM %.6f %.6f %.6f %.6f %.6f 0.000000 %s sim %s\n", o.pose.x(), o.pose.y(),
            o.pose.theta(), o.speed, o.yaw_rate, ts.c_str(), ts.c_str());
    appendf(&truth, "ODOM %.6f %.6f %.6f %.6f %.6f %.6f %s sim %s\n", true_base.x(),
            true_base.y(), true_base.theta(), kin.speed, kin.yaw_rate, kin.accel, ts.c_str(),
            ts.c_str());
    ++odom_lines;
  }

  // FLASER x y theta is the laser pose (odometry composed with the mount), odom_* the base's.
  void appendLaser(const std::vector<double>& ranges, const core::Pose2& odom_base,
                   const core::Pose2& true_base, const core::Pose2& T_base_laser,
                   const std::string& ts) {
    std::string r;
    for (double v : ranges) {
      appendf(&r, " %.6f", v);
    }
    const core::Pose2 ol = odom_base * T_base_laser;
    const core::Pose2 tl = true_base * T_base_laser;
    appendf(&raw, "FLASER %d%s %.6f %.6f %.6f %.6f %.6f %.6f %s sim %s\n", kLaserBeams, r.c_str(),
            ol.x(), ol.y(), ol.theta(), odom_base.x(), odom_base.y(), odom_base.theta(),
            ts.c_str(), ts.c_str());
    appendf(&truth, "FLASER %d%s %.6f %.6f %.6f %.6f %.6f %.6f %s sim %s\n", kLaserBeams,
            r.c_str(), tl.x(), tl.y(), tl.theta(), true_base.x(), true_base.y(),
            true_base.theta(), ts.c_str(), ts.c_str());
    ++laser_lines;
  }
};

std::vector<Micros> mergedStamps(const std::vector<Micros>& a, const std::vector<Micros>& b) {
  std::set<Micros> all(a.begin(), a.end());
  all.insert(b.begin(), b.end());
  return std::vector<Micros>(all.begin(), all.end());
}

}  // namespace

core::Status writeCarmen(const SimContext& ctx, const std::filesystem::path& dir) {
  if (core::Status s = makeDirs(dir); !s.ok()) {
    return s;
  }
  const SimConfig& c = ctx.cfg;
  const std::vector<Micros> odom_stamps = ctx.stamps(c.odometry.rate_hz);
  const bool with_laser = c.has("laser2d");
  const std::vector<Micros> laser_stamps =
      with_laser ? ctx.stamps(c.laser2d.rate_hz) : std::vector<Micros>{};
  const std::vector<Micros> stamps = mergedStamps(odom_stamps, laser_stamps);
  Rng odom_rng(c.seed, "carmen.odometry");
  const std::vector<OdometrySample> odom =
      simulateOdometry(ctx.gt, c.odometry, ctx.times(stamps), &odom_rng);
  Rng laser_rng(c.seed, "carmen.laser2d");
  const core::Pose2 T_base_laser2(c.laser2d.mount_x, c.laser2d.mount_y, c.laser2d.mount_yaw);
  const Eigen::Quaterniond laser_yaw(
      Eigen::AngleAxisd(c.laser2d.mount_yaw, Eigen::Vector3d::UnitZ()));
  const core::Pose3 T_base_laser(
      laser_yaw, Eigen::Vector3d(c.laser2d.mount_x, c.laser2d.mount_y, c.laser2d.mount_z));

  CarmenLogs logs;
  logs.appendHeader(c, ctx.unixSeconds(0));
  std::size_t odom_i = 0, laser_i = 0;
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    const Micros s = stamps[k];
    const std::string ts = ctx.unixSeconds(s);
    const double t = ctx.seconds(s);
    const core::Pose2 true_base = ctx.gt.planePose(t);
    if (odom_i < odom_stamps.size() && odom_stamps[odom_i] == s) {
      ++odom_i;
      if (c.has("odometry") || with_laser) {
        logs.appendOdom(odom[k], true_base, ctx.gt.kinematics(t), ts);
      }
    }
    if (laser_i < laser_stamps.size() && laser_stamps[laser_i] == s) {
      ++laser_i;
      logs.appendLaser(
          simulateLaser2d(ctx.scenario.world, ctx.gt.pose(t) * T_base_laser, c.laser2d, &laser_rng),
          odom[k].pose, true_base, T_base_laser2, ts);
    }
  }
  if (core::Status s = io::writeFileAtomic(dir / "sim.log", logs.raw); !s.ok()) {
    return s;
  }
  if (core::Status s = io::writeFileAtomic(dir / "ground_truth.log", logs.truth); !s.ok()) {
    return s;
  }
  // The ground truth of the laser frame in the plane (z = 0).
  const core::Pose3 T_base_laser_plane(
      laser_yaw, Eigen::Vector3d(c.laser2d.mount_x, c.laser2d.mount_y, 0.0));
  if (core::Status s = writeGroundTruthTum(ctx, dir / "ground_truth.tum", T_base_laser_plane,
                                           laser_stamps, true);
      !s.ok()) {
    return s;
  }
  std::string line = "carmen/sim.log: " + std::to_string(logs.odom_lines) + " ODOM";
  if (with_laser) {
    char laser[96];
    std::snprintf(laser, sizeof(laser), ", %zu FLASER (361 beams, %g m)", logs.laser_lines,
                  c.laser2d.max_range);
    line += laser;
  }
  ctx.summary->push_back(line + "; ground_truth.log, ground_truth.tum");
  return core::Status::Ok();
}

}  // namespace omnimapper::sim::detail
