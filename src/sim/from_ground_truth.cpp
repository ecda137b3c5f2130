#include "omnimapper/sim/from_ground_truth.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/math/so3.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::sim {

namespace fs = std::filesystem;
using core::Status;

Status FromGroundTruthOptions::validate() const {
  if (ground_truth.empty()) return Status::Error("--from-ground-truth: no ground-truth file");
  if (sensors.empty()) {
    return Status::Error(
        "--from-ground-truth: no sensor (expected --sensors gnss,odometry or one)");
  }
  for (const std::string& s : sensors) {
    if (s != "gnss" && s != "odometry") {
      return Status::Error("--from-ground-truth: unknown sensor '" + s +
                           "' (expected gnss, odometry)");
    }
  }
  if (!(gnss_rate_hz > 0.0 && gnss_rate_hz <= 1000.0)) {
    return Status::Error("--gnss-rate: expected (0, 1000] Hz");
  }
  if (!(gnss_sigma >= 0.0 && gnss_sigma <= 1000.0)) {
    return Status::Error("--gnss-sigma: expected [0, 1000] m");
  }
  if (!(odometry_translation_sigma >= 0.0 && odometry_translation_sigma <= 10.0) ||
      !(odometry_rotation_sigma >= 0.0 && odometry_rotation_sigma <= 10.0)) {
    return Status::Error("odometry sigmas: expected [0, 10] per sqrt(m)");
  }
  if (!(duration_s >= 0.0 && duration_s <= 1e7)) {
    return Status::Error("--duration: expected [0, 1e7] s");
  }
  return Status::Ok();
}

namespace {

// "%.17g": the written numbers read back to the same doubles.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

Status writeText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::Error("cannot write " + path.string());
  out << text;
  out.close();
  if (!out) return Status::Error("cannot write " + path.string());
  return Status::Ok();
}

// The ground truth's poses within --duration (all with 0); at least two.
core::Result<std::vector<core::StampedPose3>> readGroundTruth(const FromGroundTruthOptions& o) {
  auto read = io::readTrajectory(o.ground_truth);
  if (!read.ok()) return Status::Error("--from-ground-truth: " + read.error());
  std::vector<core::StampedPose3> gt;
  for (const auto& p : *read) {
    if (o.duration_s > 0.0 &&
        core::secondsBetween(read->startTime(), p.stamp) > o.duration_s + 1e-9) {
      break;
    }
    gt.push_back(p);
  }
  if (gt.size() < 2) {
    return Status::Error("--from-ground-truth: " + o.ground_truth.string() +
                         " holds fewer than two poses" +
                         (o.duration_s > 0.0 ? " in the --duration window" : ""));
  }
  return gt;
}

// One generator per sensor, seeded from (seed, sensor), so adding a sensor
// does not change another's noise.
std::mt19937_64 sensorRng(const FromGroundTruthOptions& o, std::uint64_t sensor) {
  return std::mt19937_64(o.seed * 1000003ULL + sensor);
}

// gnss.csv: the true positions at gnss_rate_hz with white noise gnss_sigma.
Status writeGnss(const FromGroundTruthOptions& o, const std::vector<core::StampedPose3>& gt,
                 const fs::path& out_dir, FromGroundTruthSummary* summary) {
  std::mt19937_64 rng = sensorRng(o, 1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::string text = "t_ns,x,y,z,sigma\n";
  const std::int64_t period = std::llround(1e9 / o.gnss_rate_hz);
  // A stamp within 1 ms before a step still counts for it (ground truths
  // are rarely exactly periodic).
  constexpr std::int64_t kSlackNs = 1'000'000;
  std::int64_t due = gt.front().stamp.nanoseconds();
  for (const auto& p : gt) {
    if (p.stamp.nanoseconds() + kSlackNs < due) continue;
    const Eigen::Vector3d z =
        p.pose.translation() + o.gnss_sigma * Eigen::Vector3d(n(rng), n(rng), n(rng));
    text += std::to_string(p.stamp.nanoseconds()) + "," + num(z.x()) + "," + num(z.y()) + "," +
            num(z.z()) + "," + num(o.gnss_sigma) + "\n";
    ++summary->gnss_fixes;
    while (due <= p.stamp.nanoseconds() + kSlackNs) due += period;
  }
  if (Status s = writeText(out_dir / "gnss.csv", text); !s) return s;
  summary->lines.push_back("gnss.csv: " + std::to_string(summary->gnss_fixes) + " fixes at " +
                           num(o.gnss_rate_hz) + " Hz, sigma " + num(o.gnss_sigma) + " m");
  return Status::Ok();
}

// odometry.csv: T_odom_body at every ground-truth stamp, the odometry frame
// being the first body pose, integrated from noisy true increments.
Status writeOdometry(const FromGroundTruthOptions& o, const std::vector<core::StampedPose3>& gt,
                     const fs::path& out_dir, FromGroundTruthSummary* summary) {
  std::mt19937_64 rng = sensorRng(o, 2);
  std::normal_distribution<double> n(0.0, 1.0);
  std::string text = "t_ns,x,y,z,qx,qy,qz,qw\n";
  core::Pose3 odom;
  for (std::size_t k = 0; k < gt.size(); ++k) {
    if (k > 0) {
      // The true increment with noise of a random walk in distance d:
      // variances proportional to d, so splitting an interval splits them.
      const core::Pose3 inc = gt[k - 1].pose.inverse() * gt[k].pose;
      const double d = inc.translation().norm();
      const Eigen::Vector3d dt =
          o.odometry_translation_sigma * std::sqrt(d) * Eigen::Vector3d(n(rng), n(rng), n(rng));
      const Eigen::Vector3d dr =
          o.odometry_rotation_sigma * std::sqrt(d) * Eigen::Vector3d(n(rng), n(rng), n(rng));
      const core::Pose3 noisy(inc.rotation() * core::expQuaternion(dr), inc.translation() + dt);
      odom = odom * noisy;
    }
    const Eigen::Quaterniond q = odom.rotation();
    const Eigen::Vector3d t = odom.translation();
    text += std::to_string(gt[k].stamp.nanoseconds()) + "," + num(t.x()) + "," + num(t.y()) + "," +
            num(t.z()) + "," + num(q.x()) + "," + num(q.y()) + "," + num(q.z()) + "," + num(q.w()) +
            "\n";
    ++summary->odometry_samples;
  }
  if (Status s = writeText(out_dir / "odometry.csv", text); !s) return s;
  summary->lines.push_back("odometry.csv: " + std::to_string(summary->odometry_samples) +
                           " poses, random walk " + num(o.odometry_translation_sigma) +
                           " m/sqrt(m), " + num(o.odometry_rotation_sigma) + " rad/sqrt(m)");
  return Status::Ok();
}

}  // namespace

core::Result<FromGroundTruthSummary> simulateFromGroundTruth(const FromGroundTruthOptions& o,
                                                             const fs::path& out_dir) {
  if (Status s = o.validate(); !s) return s;
  auto read = readGroundTruth(o);
  if (!read.ok()) return read.status();
  const std::vector<core::StampedPose3>& gt = *read;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Status::Error("cannot create " + out_dir.string() + ": " + ec.message());

  FromGroundTruthSummary summary;
  summary.ground_truth_poses = gt.size();
  summary.duration_s = core::secondsBetween(gt.front().stamp, gt.back().stamp);
  const auto has = [&](const char* s) {
    return std::find(o.sensors.begin(), o.sensors.end(), s) != o.sensors.end();
  };
  if (has("gnss")) {
    if (Status s = writeGnss(o, gt, out_dir, &summary); !s) return s;
  }
  if (has("odometry")) {
    if (Status s = writeOdometry(o, gt, out_dir, &summary); !s) return s;
  }
  auto traj = core::Trajectory::fromPoses(gt);
  if (!traj.ok()) return traj.status();
  if (Status s = io::writeTum(out_dir / "ground_truth.tum", *traj); !s) return s;
  summary.lines.push_back("ground_truth.tum: " + std::to_string(gt.size()) + " poses");
  return summary;
}

}  // namespace omnimapper::sim
