// The stock plugins in four groups, by the heavy library they need. The
// `omnimapper` program links the first group and loads the others as plugin
// modules (core/plugin/plugin_module.h) only when a config or command names
// one of their types, so a 2D laser run or `omnimapper optimize` never loads
// PCL, OpenCV, Open3D or VTK. registerBuiltinPlugins (builtin_plugins.h)
// registers all four, for programs that link omnimapper::plugins.
//
// Each function registers its group's types and returns the first error
// (a type name already registered in `registry`).
#pragma once

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

/// No heavy dependency (omnimapper::plugins_linked): odometry, gps, trajectory,
/// graph, csv_log, occupancy_grid, carmen, scan_matcher_2d, kaist, g2o_graph,
/// euroc, pointcloud_map, imu_preintegration.
core::Status registerLinkedPlugins(core::PluginRegistry& registry);

/// PCL, directly or through omnimapper::registration (omnimapper::plugins_pcl,
/// module libomnimapper_module_pcl.so): pcd_sequence, kitti_velodyne, icp_3d,
/// lidar_odometry, plane_landmarks.
core::Status registerPclPlugins(core::PluginRegistry& registry);

/// OpenCV (omnimapper::plugins_opencv, module libomnimapper_module_opencv.so):
/// tum_rgbd, seven_scenes, redwood, rgbd_odometry.
core::Status registerOpenCvPlugins(core::PluginRegistry& registry);

/// Open3D (omnimapper::plugins_open3d, module libomnimapper_module_open3d.so):
/// tsdf_mesh.
core::Status registerOpen3dPlugins(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
