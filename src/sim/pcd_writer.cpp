// PCD output (pcd/): one binary PCD v0.7 file per 3D scan, points in the
// lidar frame, plus the lidar's noisy odometry poses and its ground truth.
// PCD "binary" data is the packed array of the declared fields, here
// float32 x y z intensity (16 bytes a point), in the machine's (little-endian)
// byte order, which is what PCL writes and reads.
#include <cstring>
#include <set>

#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/trajectory_file.h"
#include "sim_context.h"

namespace omnimapper::sim::detail {

core::Status writePcd(const SimContext& ctx, const std::filesystem::path& dir) {
  if (core::Status s = makeDirs(dir); !s.ok()) {
    return s;
  }
  const SimConfig& c = ctx.cfg;
  const core::Pose3 T_base_lidar = lidarMount(c.lidar3d);
  std::size_t total = 0;
  for (std::size_t i = 0; i < ctx.lidar_stamps.size(); ++i) {
    const auto& pts = ctx.lidar_scans[i];
    std::string out;
    appendf(&out,
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE "
            "4 4 4 4\n"
            "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH %zu\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
            "%zu\nDATA binary\n",
            pts.size(), pts.size());
    const std::size_t header = out.size();
    out.resize(header + pts.size() * sizeof(LidarPoint));
    if (!pts.empty()) {
      std::memcpy(out.data() + header, pts.data(), pts.size() * sizeof(LidarPoint));
    }
    const std::string name = ctx.unixSeconds(ctx.lidar_stamps[i]) + ".pcd";
    if (core::Status s = io::writeFileAtomic(dir / name, out); !s.ok()) {
      return s;
    }
    total += pts.size();
  }
  // Odometry poses of the lidar: the wheel-odometry model at its rate (and at
  // the scan stamps), lifted onto the driving plane, composed with the mount.
  std::set<Micros> all(ctx.lidar_stamps.begin(), ctx.lidar_stamps.end());
  for (Micros s : ctx.stamps(c.odometry.rate_hz)) {
    all.insert(s);
  }
  const std::vector<Micros> st(all.begin(), all.end());
  Rng rng(c.seed, "pcd.odometry");
  const auto od = simulateOdometry(ctx.gt, c.odometry, ctx.times(st), &rng);
  core::Trajectory poses;
  std::size_t j = 0;
  for (std::size_t k = 0; k < st.size() && j < ctx.lidar_stamps.size(); ++k) {
    if (st[k] != ctx.lidar_stamps[j]) {
      continue;
    }
    core::Status s = poses.append(core::Timestamp(ctx.unixNanos(st[k])),
                                  liftToWorld(ctx, od[k].pose) * T_base_lidar);
    if (!s.ok()) {
      return s;
    }
    ++j;
  }
  if (core::Status s = io::writeTum(dir / "poses.txt", poses); !s.ok()) {
    return s;
  }
  if (core::Status s =
          writeGroundTruthTum(ctx, dir / "ground_truth.tum", T_base_lidar, ctx.lidar_stamps);
      !s.ok()) {
    return s;
  }
  ctx.summary->push_back("pcd/: " + std::to_string(ctx.lidar_stamps.size()) + " scans (" +
                         std::to_string(total) +
                         " points, VLP-16), poses.txt (odometry), ground_truth.tum");
  return core::Status::Ok();
}

core::Status writeCsvLog(const SimContext& ctx, const std::filesystem::path& dir) {
  // The csv_log reader's layout (configs/odometry_gps_2d.yaml): odometry.csv
  // t,x,y,theta (planar odometry, plane frame) and gps.csv t,x,y (world ENU).
  if (core::Status s = makeDirs(dir); !s.ok()) {
    return s;
  }
  const SimConfig& c = ctx.cfg;
  const std::vector<Micros> so = ctx.stamps(c.odometry.rate_hz);
  Rng rng(c.seed, "csv_log.odometry");
  const auto od = simulateOdometry(ctx.gt, c.odometry, ctx.times(so), &rng);
  std::string odom = "t,x,y,theta\n";
  for (std::size_t k = 0; k < so.size(); ++k) {
    appendf(&odom, "%s,%.9f,%.9f,%.9f\n", ctx.unixSeconds(so[k]).c_str(), od[k].pose.x(),
            od[k].pose.y(), od[k].pose.theta());
  }
  const std::vector<Micros> sg = ctx.stamps(c.gps.rate_hz);
  Rng grng(c.seed, "csv_log.gps");
  std::string gps = "t,x,y\n";
  for (Micros s : sg) {
    const Eigen::Vector3d p = ctx.gt.pose(ctx.seconds(s)).translation();
    const double nx = grng.normal(c.gps.horizontal_sigma), ny = grng.normal(c.gps.horizontal_sigma);
    appendf(&gps, "%s,%.6f,%.6f\n", ctx.unixSeconds(s).c_str(), p.x() + nx, p.y() + ny);
  }
  if (core::Status s = io::writeFileAtomic(dir / "odometry.csv", odom); !s.ok()) {
    return s;
  }
  if (core::Status s = io::writeFileAtomic(dir / "gps.csv", gps); !s.ok()) {
    return s;
  }
  std::vector<Micros> extra = so;
  extra.insert(extra.end(), sg.begin(), sg.end());
  if (core::Status s = writeGroundTruthTum(ctx, dir / "ground_truth.tum", core::Pose3(), extra);
      !s.ok()) {
    return s;
  }
  ctx.summary->push_back("csv_log/: odometry.csv (" + std::to_string(so.size()) + "), gps.csv (" +
                         std::to_string(sg.size()) + "), ground_truth.tum");
  return core::Status::Ok();
}

}  // namespace omnimapper::sim::detail
