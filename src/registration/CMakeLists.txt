# 3D registration (docs/registration.md). nanoflann, robin-map and PCL are
# private: only core types and Eigen appear in the public headers.
omnimapper_add_library(registration
  SOURCES
    cloud.cpp
    voxel_grid.cpp
    kd_tree.cpp
    local_geometry.cpp
    robust_kernel.cpp
    voxel_hash_map.cpp
    registration.cpp
    cloud_io.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS nanoflann::nanoflann tsl::robin_map pcl_common pcl_io omnimapper::io)
