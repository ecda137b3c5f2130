// The stock plugins that need OpenCV (plugin_groups.h).
#include "omnimapper/plugins/plugin_groups.h"
#include "omnimapper/plugins/redwood_reader.h"
#include "omnimapper/plugins/rgbd_odometry.h"
#include "omnimapper/plugins/seven_scenes_reader.h"
#include "omnimapper/plugins/tum_rgbd_reader.h"

namespace omnimapper::plugins {

core::Status registerOpenCvPlugins(core::PluginRegistry& registry) {
  using Register = core::Status (*)(core::PluginRegistry&);
  // One line per plugin, so parallel additions merge cleanly.
  const Register all[] = {
      registerTumRgbdReader,
      registerSevenScenesReader,
      registerRedwoodReader,
      registerRgbdOdometryPlugin,
  };
  for (Register r : all) {
    if (core::Status s = r(registry); !s) return s;
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins
