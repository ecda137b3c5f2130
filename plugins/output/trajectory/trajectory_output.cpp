#include "omnimapper/plugins/trajectory_output.h"

#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

const core::ParamSchema<TrajectoryOutputOptions>& TrajectoryOutput::schema() {
  using O = TrajectoryOutputOptions;
  return detail::schemaOnce<O>("trajectory", [](core::ParamSchema<O>& s) {
    detail::addOutputFileParams(s);
    s.flagSet("formats", {{"tum", &O::tum}, {"kitti", &O::kitti}},
              "file formats: `tum`, `kitti` or both (`tum,kitti`)");
  });
}

Result<TrajectoryOutputOptions> TrajectoryOutput::optionsFrom(const core::ParameterMap& p) {
  return schema().read(p);
}

core::Trajectory TrajectoryOutput::trajectoryOf(const core::MapSnapshot& snapshot) {
  return core::trajectoryOf(snapshot);
}

Status TrajectoryOutput::write(const core::MapSnapshot& snapshot) {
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

Status registerTrajectoryOutput(core::PluginRegistry& registry) {
  return registry.registerOutputPlugin("trajectory", detail::outputFactoryOf<TrajectoryOutput>(),
                                       TrajectoryOutput::schema().table());
}

}  // namespace omnimapper::plugins
