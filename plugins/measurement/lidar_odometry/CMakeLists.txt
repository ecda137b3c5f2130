omnimapper_add_plugin(lidar_odometry
  SOURCES lidar_odometry_pipeline.cpp lidar_odometry.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::registration)
