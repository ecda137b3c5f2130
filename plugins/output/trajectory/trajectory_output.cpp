#include "omnimapper/plugins/trajectory_output.h"

#include <algorithm>
#include <map>

#include "omnimapper/core/data/pose_track.h"
#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"

namespace omnimapper::plugins {

const core::ParamSchema<TrajectoryOutputOptions>& TrajectoryOutput::schema() {
  using O = TrajectoryOutputOptions;
  return detail::schemaOnce<O>("trajectory", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.flagSet("formats", {{"tum", &O::tum}, {"kitti", &O::kitti}},
              "file formats: `tum`, `kitti` or both (`tum,kitti`)");
    s.flag("every_measurement", &O::every_measurement,
           "2D: also a pose at every measurement a front end tracked between keyframes "
           "(scan_matcher_2d: every scan), the optimised keyframes plus the tracked motion");
  });
}

Result<TrajectoryOutputOptions> TrajectoryOutput::optionsFrom(const core::ParameterMap& p) {
  return schema().read(p);
}

core::Trajectory TrajectoryOutput::trajectoryOf(const core::MapSnapshot& snapshot) {
  return core::trajectoryOf(snapshot);
}

core::Trajectory TrajectoryOutput::denseTrajectoryOf(const core::MapSnapshot& snapshot) {
  core::Trajectory sparse = core::trajectoryOf(snapshot);
  if (snapshot.dimension != 2 || !snapshot.attached) return sparse;
  std::map<core::Timestamp, core::Pose3> poses;
  const auto pose2Of = [&](core::Key key) -> std::optional<core::Pose2> {
    const core::Variable* v = snapshot.estimates.find(key);
    if (v == nullptr || v->type().kind != core::VariableKind::kPose2) return std::nullopt;
    return v->pose2();
  };
  const auto lift = [](const core::Pose2& p) {
    return core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(p.theta(), Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(p.x(), p.y(), 0.0));
  };
  for (const core::AttachedData& a : *snapshot.attached) {
    const auto track = std::dynamic_pointer_cast<const core::PoseTrack2>(a.data);
    if (!track) continue;
    const std::optional<core::Pose2> X_k = pose2Of(a.pose);
    if (!X_k) continue;  // marginalised or never optimised: no estimate to start from
    std::optional<core::Pose2> X_n;
    if (track->next) X_n = pose2Of(track->next->key);
    for (const core::PoseTrack2::Entry& e : track->entries) {
      core::Pose2 forward = *X_k * e.T_kf_base;
      if (X_n) {
        // The tracked motion drifts; blending the estimate that starts at k
        // with the one that ends at n spreads the loop-closure correction of
        // the interval over it (linear in path length, as odometry error grows).
        const core::Pose2 backward = *X_n * track->next->T_kf_next.inverse() * e.T_kf_base;
        double alpha = 0.0;
        if (track->next->path >= 0.01) {
          alpha = e.path / track->next->path;
        } else {
          const double span = core::secondsBetween(a.stamp, track->next->stamp);
          alpha = span > 0.0 ? core::secondsBetween(a.stamp, e.stamp) / span : 0.5;
        }
        forward = core::interpolate(forward, backward, std::clamp(alpha, 0.0, 1.0));
      }
      poses.emplace(e.stamp, lift(forward));
    }
  }
  if (poses.empty()) return sparse;
  // Keyframe stamps keep the keyframe estimate (emplace would not replace it).
  for (const core::StampedPose3& p : sparse) poses[p.stamp] = p.pose;
  core::Trajectory dense;
  for (const auto& [t, pose] : poses) (void)dense.append(t, pose);
  return dense;
}

Status TrajectoryOutput::write(const core::MapSnapshot& snapshot) {
  const core::Trajectory traj =
      options_.every_measurement ? denseTrajectoryOf(snapshot) : trajectoryOf(snapshot);
  const std::filesystem::path base = options_.output_dir / options_.basename;
  if (options_.tum) {
    if (Status s = io::writeTum(base.string() + ".tum", traj); !s) return s;
  }
  if (options_.kitti) {
    if (Status s = io::writeKitti(base.string() + ".kitti", traj, base.string() + ".times.txt"); !s)
      return s;
  }
  return Status::Ok();
}

Status registerTrajectoryOutput(core::PluginRegistry& registry) {
  return detail::registerOutput<TrajectoryOutput>(registry, "trajectory");
}

}  // namespace omnimapper::plugins
