// The stock plugins that need no heavy dependency (plugin_groups.h).
#include "omnimapper/plugins/carmen_reader.h"
#include "omnimapper/plugins/csv_log_reader.h"
#include "omnimapper/plugins/euroc_reader.h"
#include "omnimapper/plugins/g2o_graph_reader.h"
#include "omnimapper/plugins/gps_plugin.h"
#include "omnimapper/plugins/graph_output.h"
#include "omnimapper/plugins/imu_preintegration_plugin.h"
#include "omnimapper/plugins/kaist_reader.h"
#include "omnimapper/plugins/occupancy_grid_output.h"
#include "omnimapper/plugins/odometry_plugin.h"
#include "omnimapper/plugins/plugin_groups.h"
#include "omnimapper/plugins/pointcloud_map_output.h"
#include "omnimapper/plugins/scan_matcher_2d.h"
#include "omnimapper/plugins/trajectory_output.h"

namespace omnimapper::plugins {

core::Status registerLinkedPlugins(core::PluginRegistry& registry) {
  using Register = core::Status (*)(core::PluginRegistry&);
  // One line per plugin, so parallel additions merge cleanly.
  const Register all[] = {
      registerOdometryPlugin,
      registerGpsPlugin,
      registerTrajectoryOutput,
      registerGraphOutput,
      registerCsvLogReader,
      registerOccupancyGridOutput,
      registerCarmenReader,
      registerScanMatcher2dPlugin,
      registerKaistReader,
      registerG2oGraphPlugins,
      registerEurocReader,
      registerPointCloudMapOutput,
      registerImuPreintegrationPlugin,
  };
  for (Register r : all) {
    if (core::Status s = r(registry); !s) return s;
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins
