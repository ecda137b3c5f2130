omnimapper_add_plugin(pointcloud_map SOURCES pointcloud_map_output.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io)
