#include "omnimapper/plugins/builtin_plugins.h"

#include "omnimapper/plugins/carmen_reader.h"
#include "omnimapper/plugins/csv_log_reader.h"
#include "omnimapper/plugins/euroc_reader.h"
#include "omnimapper/plugins/g2o_graph_reader.h"
#include "omnimapper/plugins/gps_plugin.h"
#include "omnimapper/plugins/graph_output.h"
#include "omnimapper/plugins/icp_3d.h"
#include "omnimapper/plugins/imu_preintegration_plugin.h"
#include "omnimapper/plugins/kaist_reader.h"
#include "omnimapper/plugins/kitti_velodyne_reader.h"
#include "omnimapper/plugins/lidar_odometry.h"
#include "omnimapper/plugins/occupancy_grid_output.h"
#include "omnimapper/plugins/odometry_plugin.h"
#include "omnimapper/plugins/pcd_sequence_reader.h"
#include "omnimapper/plugins/plane_landmarks.h"
#include "omnimapper/plugins/pointcloud_map_output.h"
#include "omnimapper/plugins/redwood_reader.h"
#include "omnimapper/plugins/rgbd_odometry.h"
#include "omnimapper/plugins/scan_matcher_2d.h"
#include "omnimapper/plugins/seven_scenes_reader.h"
#include "omnimapper/plugins/trajectory_output.h"
#include "omnimapper/plugins/tsdf_mesh_output.h"
#include "omnimapper/plugins/tum_rgbd_reader.h"

namespace omnimapper::plugins {

core::Status registerBuiltinPlugins(core::PluginRegistry& registry) {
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
      registerTumRgbdReader,
      registerPcdSequenceReader,
      registerScanMatcher2dPlugin,
      registerRgbdOdometryPlugin,
      registerKaistReader,
      registerG2oGraphPlugins,
      registerEurocReader,
      registerLidarOdometryPlugins,
      registerPointCloudMapOutput,
      registerKittiVelodyneReader,
      registerIcp3dPlugin,
      registerSevenScenesReader,
      registerRedwoodReader,
      registerTsdfMeshOutput,
      registerImuPreintegrationPlugin,
      registerPlaneLandmarksPlugins,
  };
  for (Register r : all) {
    if (core::Status s = r(registry); !s) return s;
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins
