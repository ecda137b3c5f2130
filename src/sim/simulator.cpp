// The top-level step of the simulator: world -> ground truth -> one writer
// per output folder. Each writer draws its noise from its own named random
// streams, so the folders are independent of each other.
#include "omnimapper/sim/simulator.h"

#include <Eigen/Geometry>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <set>
#include <system_error>

#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/sim/sensor_models.h"
#include "sim_context.h"

namespace omnimapper::sim {

namespace detail {

std::string SimContext::unixSeconds(Micros rel) const {
  const Micros us = start_us + rel;
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%" PRId64 ".%06" PRId64, us / 1000000, us % 1000000);
  return buf;
}

std::vector<Micros> SimContext::stamps(double rate_hz, Micros offset) const {
  std::vector<Micros> out;
  const Micros end = static_cast<Micros>(std::floor(gt.duration() * 1e6));
  for (std::int64_t k = 0;; ++k) {
    const Micros t =
        static_cast<Micros>(std::llround(static_cast<double>(k) * 1e6 / rate_hz)) + offset;
    if (t > end) {
      break;
    }
    if (t >= 0) {
      out.push_back(t);
    }
  }
  return out;
}

std::vector<double> SimContext::times(const std::vector<Micros>& stamps) const {
  std::vector<double> t;
  t.reserve(stamps.size());
  for (Micros s : stamps) {
    t.push_back(seconds(s));
  }
  return t;
}

void appendf(std::string* out, const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  if (n < 0) {
    return;
  }
  if (static_cast<std::size_t>(n) < sizeof(buf)) {
    out->append(buf, static_cast<std::size_t>(n));
    return;
  }
  std::string big(static_cast<std::size_t>(n) + 1, '\0');
  va_start(args, fmt);
  std::vsnprintf(big.data(), big.size(), fmt, args);
  va_end(args);
  out->append(big.data(), static_cast<std::size_t>(n));
}

core::Status makeDirs(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return core::Status::Error("cannot create folder '" + dir.string() + "': " + ec.message());
  }
  return core::Status::Ok();
}

core::Status writeGroundTruthTum(const SimContext& ctx, const std::filesystem::path& path,
                                 const core::Pose3& T_base_F, const std::vector<Micros>& extra,
                                 bool in_plane_frame) {
  const core::Pose3 T_plane_world = ctx.gt.T_world_plane().inverse();
  std::set<Micros> all(extra.begin(), extra.end());
  for (Micros s : ctx.stamps(ctx.cfg.time.gt_rate_hz)) {
    all.insert(s);
  }
  core::Trajectory traj;
  traj.reserve(all.size());
  for (Micros s : all) {
    core::Pose3 T = ctx.gt.pose(ctx.seconds(s)) * T_base_F;
    if (in_plane_frame) {
      T = T_plane_world * T;
    }
    core::Status st = traj.append(core::Timestamp(ctx.unixNanos(s)), T);
    if (!st.ok()) {
      return st;
    }
  }
  return io::writeTum(path, traj);
}

core::Pose3 liftToWorld(const SimContext& ctx, const core::Pose2& p) {
  const core::Pose3 T_plane_base(
      Eigen::Quaterniond(Eigen::AngleAxisd(p.theta(), Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(p.x(), p.y(), 0.0));
  return ctx.gt.T_world_plane() * T_plane_base;
}

core::Pose3 lidarMount(const Lidar3dOptions& o) {
  const double d = M_PI / 180.0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(o.mount_yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(o.mount_pitch_deg * d, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(o.mount_roll_deg * d, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return core::Pose3(R, Eigen::Vector3d(o.mount_x, o.mount_y, o.mount_z));
}

void simulateLidarScans(SimContext* ctx) {
  const Lidar3dOptions& o = ctx->cfg.lidar3d;
  const std::vector<Micros> all = ctx->stamps(o.rate_hz);
  const std::size_t n = all.size();
  const std::size_t keep = (o.max_scans > 0 && n > static_cast<std::size_t>(o.max_scans))
                               ? static_cast<std::size_t>(o.max_scans)
                               : n;
  Rng rng(ctx->cfg.seed, "lidar3d");
  const core::Pose3 T_base_lidar = lidarMount(o);
  for (std::size_t i = 0; i < keep; ++i) {
    const Micros s = all[i * n / keep];
    ctx->lidar_stamps.push_back(s);
    ctx->lidar_scans.push_back(simulateLidar3d(
        ctx->scenario.world, ctx->gt.pose(ctx->seconds(s)) * T_base_lidar, o, &rng));
  }
}

// Bytes simulate() would write, from the message counts and typical sizes of
// their lines (text) or files (images, clouds). A rough figure on purpose: it
// only has to refuse a run that would fill memory and disk (a day of 10 Hz
// laser is some 6 GB of logs) before any work is done.
double estimatedOutputBytes(const SimConfig& c, double duration_s) {
  const auto count = [duration_s](double rate_hz) {
    return std::floor(duration_s * rate_hz) + 1.0;
  };
  const bool planar_world = c.world != "campus";
  const double tum_line = 110.0;  // stamp and 7 numbers of 17 digits
  double bytes = 0.0;
  if (c.has("laser2d") || (c.has("odometry") && planar_world)) {
    // Two logs (raw, truth): ODOM lines, FLASER lines of 361 "%.6f" ranges.
    bytes += 2.0 * count(c.odometry.rate_hz) * 120.0;
    if (c.has("laser2d")) {
      bytes += 2.0 * count(c.laser2d.rate_hz) * (kLaserBeams * 10.0 + 150.0);
      bytes += count(c.laser2d.rate_hz) * tum_line;
    }
    bytes += count(c.time.gt_rate_hz) * tum_line;
  }
  if (c.has("imu") || c.has("gps") || c.has("lidar3d") || c.has("odometry")) {
    bytes += count(c.imu.rate_hz) * 200.0 + count(c.encoder.rate_hz) * 40.0 +
             count(c.gps.rate_hz) * 120.0 + count(c.gps.vrs_rate_hz) * 120.0 +
             count(c.time.gt_rate_hz) * tum_line;
  }
  if (c.has("lidar3d")) {
    const double scans = c.lidar3d.max_scans > 0
                             ? std::min<double>(c.lidar3d.max_scans, count(c.lidar3d.rate_hz))
                             : count(c.lidar3d.rate_hz);
    bytes += scans * 16.0 * (360.0 / c.lidar3d.azimuth_step_deg) * 16.0;  // 16 rings, 16 B/point
  }
  if (c.has("rgbd")) {
    const double frames = c.rgbd.max_frames > 0
                              ? std::min<double>(c.rgbd.max_frames, count(c.rgbd.rate_hz))
                              : count(c.rgbd.rate_hz);
    bytes += frames * c.rgbd.width * c.rgbd.height * 2.5;  // PNG colour + 16-bit depth
  }
  return bytes;
}

namespace {

// Before the ground truth: at its control rate a day of it alone is a
// gigabyte. (duration_s 0 is one loop, minutes at most.)
core::Status checkOutputSize(const SimConfig& config) {
  const double estimate_mb =
      estimatedOutputBytes(config, config.trajectory.duration_s) / (1024.0 * 1024.0);
  if (estimate_mb <= config.max_output_mb) return core::Status::Ok();
  std::string sensors;
  for (const std::string& n : config.sensors) sensors += (sensors.empty() ? "" : ",") + n;
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "this run would write about %.0f MiB (%.0f s of %s), more than the limit of "
                "%g MiB; shorten --duration, drop sensors, or raise --max-output-mb",
                estimate_mb, config.trajectory.duration_s, sensors.c_str(), config.max_output_mb);
  return core::Status::Error(buf);
}

// Each dataset folder whose sensors the config simulates, in the formats'
// own layouts; the 2D formats only for planar worlds (not "campus").
core::Status writeDatasets(const SimContext& ctx, bool planar_world,
                           const std::filesystem::path& out_dir) {
  const SimConfig& c = ctx.cfg;
  if (c.has("laser2d") || (c.has("odometry") && planar_world)) {
    if (core::Status s = writeCarmen(ctx, out_dir / "carmen"); !s.ok()) return s;
  }
  if (c.has("imu") || c.has("gps") || (!planar_world && (c.has("lidar3d") || c.has("odometry")))) {
    if (core::Status s = writeKaist(ctx, out_dir / "kaist"); !s.ok()) return s;
  }
  if (c.has("lidar3d")) {
    if (core::Status s = writePcd(ctx, out_dir / "pcd"); !s.ok()) return s;
  }
  if (c.has("rgbd")) {
    if (core::Status s = writeTumRgbd(ctx, out_dir / "tum_rgbd"); !s.ok()) return s;
  }
  if (c.has("odometry") && c.has("gps")) {
    if (core::Status s = writeCsvLog(ctx, out_dir / "csv_log"); !s.ok()) return s;
  }
  return core::Status::Ok();
}

core::Status writeLandmarks(const World& world, const std::filesystem::path& path) {
  std::string lm = "# id,x,y,z (world frame, m)\n";
  for (const Landmark& l : world.landmarks()) {
    appendf(&lm, "%d,%.6f,%.6f,%.6f\n", l.id, l.position.x(), l.position.y(), l.position.z());
  }
  return io::writeFileAtomic(path, lm);
}

}  // namespace

}  // namespace detail

core::Result<SimSummary> simulate(const SimConfig& config, const std::filesystem::path& out_dir) {
  using namespace detail;
  if (core::Status s = config.validate(); !s.ok()) {
    return s;
  }
  if (core::Status s = checkOutputSize(config); !s.ok()) {
    return s;
  }
  SimContext ctx;
  ctx.cfg = config.scaledNoise();
  auto scenario = makeScenario(config.world, config.scenario);
  if (!scenario.ok()) {
    return scenario.status();
  }
  ctx.scenario = std::move(scenario).value();
  auto gt = GroundTruth::generate(ctx.scenario, config.trajectory);
  if (!gt.ok()) {
    return gt.status();
  }
  ctx.gt = std::move(gt).value();
  // Temporaries of a writer killed in an earlier run into this folder.
  io::removeStaleTemporaries(out_dir);
  ctx.start_us = static_cast<Micros>(std::llround(config.time.start_s * 1e6));
  SimSummary summary;
  summary.duration_s = ctx.gt.duration();
  summary.distance_m = ctx.gt.distance(ctx.gt.duration());
  ctx.summary = &summary.lines;
  if (core::Status s = makeDirs(out_dir); !s.ok()) {
    return s;
  }

  if (ctx.cfg.has("lidar3d")) {
    simulateLidarScans(&ctx);
  }
  if (core::Status s = writeDatasets(ctx, config.world != "campus", out_dir); !s.ok()) {
    return s;
  }
  if (core::Status s = writeLandmarks(ctx.scenario.world, out_dir / "landmarks.csv"); !s.ok()) {
    return s;
  }
  summary.lines.push_back(
      "landmarks.csv: " + std::to_string(ctx.scenario.world.landmarks().size()) +
      " point landmarks");
  return summary;
}

std::string formatSimReport(const SimConfig& config, const SimSummary& summary,
                            const std::filesystem::path& out_dir) {
  std::string sensors;
  for (const std::string& s : config.sensors) {
    sensors += (sensors.empty() ? "" : ",") + s;
  }
  char head[256];
  std::snprintf(
      head, sizeof(head),
      "simulated world '%s', sensors %s, seed %llu, noise scale %g: %.1f s, %.1f m driven",
      config.world.c_str(), sensors.c_str(), static_cast<unsigned long long>(config.seed),
      config.noise_scale, summary.duration_s, summary.distance_m);
  std::string out = std::string(head) + "\n";
  for (const std::string& line : summary.lines) {
    out += "  " + out_dir.string() + "/" + line + "\n";
  }
  return out;
}

}  // namespace omnimapper::sim
