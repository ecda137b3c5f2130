# Built-in plugins: one library per plugin (omnimapper::plugin_<name>), each
# with an explicit register function, and the omnimapper::plugins aggregate
# with registerBuiltinPlugins(). Public headers live in each plugin's
# include/ folder (installed under include/omnimapper/plugins/).

# omnimapper_add_plugin(name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
function(omnimapper_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  omnimapper_add_library(plugin_${name} SOURCES ${ARG_SOURCES}
    PUBLIC_DEPS ${ARG_PUBLIC_DEPS} PRIVATE_DEPS ${ARG_PRIVATE_DEPS})
  target_include_directories(omnimapper_plugin_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${PROJECT_SOURCE_DIR}/plugins/common)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

add_subdirectory(pose/odometry)
add_subdirectory(measurement/gps)
add_subdirectory(output/trajectory)
add_subdirectory(output/graph)
add_subdirectory(output/occupancy_grid)
add_subdirectory(dataset/carmen)
add_subdirectory(measurement/scan_matcher_2d)
add_subdirectory(measurement/rgbd_odometry)
add_subdirectory(dataset/tum_rgbd)
add_subdirectory(dataset/pcd_sequence)

# plugins/dataset/: dataset readers (and the plugins that come with them).
add_subdirectory(dataset/kaist)
add_subdirectory(dataset/g2o_graph)
add_subdirectory(dataset/euroc)
add_subdirectory(dataset/csv_log)
add_subdirectory(measurement/lidar_odometry)
add_subdirectory(output/pointcloud_map)
add_subdirectory(measurement/icp_3d)
add_subdirectory(dataset/kitti_velodyne)
add_subdirectory(dataset/seven_scenes)
add_subdirectory(dataset/redwood)
add_subdirectory(output/tsdf_mesh)
add_subdirectory(measurement/imu_preintegration)
add_subdirectory(measurement/plane_landmarks)

# The stock plugins in four groups by heavy dependency (plugin_groups.h): the
# `omnimapper` program links plugins_linked and loads the other three as
# plugin modules (apps/omnimapper/CMakeLists.txt builds them); the
# omnimapper::plugins aggregate links all four, for library users.
# omnimapper_add_plugin_group(name SOURCE file PLUGINS plugin...)
function(omnimapper_add_plugin_group name)
  cmake_parse_arguments(ARG "" "SOURCE" "PLUGINS" ${ARGN})
  set(deps "")
  foreach(plugin IN LISTS ARG_PLUGINS)
    list(APPEND deps omnimapper::plugin_${plugin})
  endforeach()
  omnimapper_add_library(plugins_${name} SOURCES ${ARG_SOURCE}
    PUBLIC_DEPS omnimapper::core PRIVATE_DEPS ${deps})
  target_include_directories(omnimapper_plugins_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
endfunction()
omnimapper_add_plugin_group(linked SOURCE groups/linked_plugins.cpp
  PLUGINS odometry gps trajectory graph csv_log occupancy_grid carmen scan_matcher_2d kaist
          g2o_graph euroc pointcloud_map imu_preintegration)
omnimapper_add_plugin_group(pcl SOURCE groups/pcl_plugins.cpp
  PLUGINS pcd_sequence kitti_velodyne icp_3d lidar_odometry plane_landmarks)
omnimapper_add_plugin_group(opencv SOURCE groups/opencv_plugins.cpp
  PLUGINS tum_rgbd seven_scenes redwood rgbd_odometry)
omnimapper_add_plugin_group(open3d SOURCE groups/open3d_plugins.cpp PLUGINS tsdf_mesh)

omnimapper_add_library(plugins
  SOURCES builtin_plugins.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS omnimapper::plugins_linked omnimapper::plugins_pcl omnimapper::plugins_opencv
               omnimapper::plugins_open3d)
target_include_directories(omnimapper_plugins PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
