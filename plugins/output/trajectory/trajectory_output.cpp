#include "omnimapper/plugins/trajectory_output.h"

#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/io/trajectory_file.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Result;
using core::Status;

Result<TrajectoryOutputOptions> TrajectoryOutput::optionsFrom(const core::ParameterMap& p) {
  if (Status s = p.checkKnownKeys({"output_dir", "basename", "formats", "write_on_update"}); !s) {
    return s;
  }
  TrajectoryOutputOptions o;
  if (Status s = detail::readOutputFileParams(p, &o.output_dir, &o.basename, &o.write_on_update);
      !s) {
    return s;
  }
  auto formats = p.getString("formats", "tum");
  if (!formats.ok()) return formats.status();
  o.tum = o.kitti = false;
  for (const std::string& f : detail::splitList(*formats)) {
    if (f == "tum") {
      o.tum = true;
    } else if (f == "kitti") {
      o.kitti = true;
    } else {
      return Status::Error(p.describeKey("formats") + ": unknown format '" + f +
                           "' (expected tum, kitti or both: \"tum,kitti\")");
    }
  }
  if (!o.tum && !o.kitti) return Status::Error(p.describeKey("formats") + ": no format given");
  return o;
}

core::Trajectory TrajectoryOutput::trajectoryOf(const core::MapSnapshot& snapshot) {
  core::Trajectory traj;
  traj.reserve(snapshot.trajectory.size());
  for (const auto& [t, key] : snapshot.trajectory) {
    const core::Variable* v = snapshot.estimates.find(key);
    if (v == nullptr) continue;  // marginalised without a retained estimate
    const core::Pose3 pose =
        v->type().kind == core::VariableKind::kPose2 ? core::liftToPose3(v->pose2()) : v->pose3();
    traj.append(t, pose);  // std::map order: strictly increasing stamps
  }
  return traj;
}

Status TrajectoryOutput::write(const core::MapSnapshot& snapshot) const {
  const core::Trajectory traj = trajectoryOf(snapshot);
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

Status TrajectoryOutput::onUpdate(const core::MapSnapshot& snapshot) {
  return options_.write_on_update ? write(snapshot) : Status::Ok();
}

Status TrajectoryOutput::onFinish(const core::MapSnapshot& snapshot) { return write(snapshot); }

Status registerTrajectoryOutput(core::PluginRegistry& registry) {
  return registry.registerOutputPlugin(
      "trajectory",
      [](const std::string& name,
         const core::ParameterMap& params) -> Result<std::unique_ptr<core::OutputPlugin>> {
        auto options = TrajectoryOutput::optionsFrom(params);
        if (!options.ok()) return options.status();
        return std::unique_ptr<core::OutputPlugin>(
            std::make_unique<TrajectoryOutput>(name, *options));
      });
}

}  // namespace omnimapper::plugins
