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

omnimapper_add_library(plugins
  SOURCES builtin_plugins.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS omnimapper::io omnimapper::plugin_odometry omnimapper::plugin_gps
               omnimapper::plugin_trajectory omnimapper::plugin_graph)
# One line per plugin added later, so parallel additions merge cleanly.
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_occupancy_grid)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_carmen)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_csv_log)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_scan_matcher_2d)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_rgbd_odometry)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_tum_rgbd)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_pcd_sequence)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_kaist)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_g2o_graph)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_euroc)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_lidar_odometry)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_pointcloud_map)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_icp_3d)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_kitti_velodyne)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_seven_scenes omnimapper::plugin_redwood)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_tsdf_mesh)
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_plane_landmarks)
target_include_directories(omnimapper_plugins PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
target_link_libraries(omnimapper_plugins PRIVATE omnimapper::plugin_imu_preintegration)
