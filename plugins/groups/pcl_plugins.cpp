// The stock plugins that need PCL, directly or through omnimapper::registration (plugin_groups.h).
#include "omnimapper/plugins/icp_3d.h"
#include "omnimapper/plugins/kitti_velodyne_reader.h"
#include "omnimapper/plugins/lidar_odometry.h"
#include "omnimapper/plugins/pcd_sequence_reader.h"
#include "omnimapper/plugins/plane_landmarks.h"
#include "omnimapper/plugins/plugin_groups.h"

namespace omnimapper::plugins {

core::Status registerPclPlugins(core::PluginRegistry& registry) {
  using Register = core::Status (*)(core::PluginRegistry&);
  // One line per plugin, so parallel additions merge cleanly.
  const Register all[] = {
      registerPcdSequenceReader,    registerKittiVelodyneReader,   registerIcp3dPlugin,
      registerLidarOdometryPlugins, registerPlaneLandmarksPlugins,
  };
  for (Register r : all) {
    if (core::Status s = r(registry); !s) return s;
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins
