# KITTI .bin scans are parsed by omnimapper::registration (readKittiBin); the
# public header uses core types only.
omnimapper_add_plugin(kitti_velodyne SOURCES kitti_velodyne_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io
  PRIVATE_DEPS omnimapper::registration)
