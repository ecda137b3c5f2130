# Plugin unit tests (tests mirror plugins/): a FakeMapperContext stands in for
# the Mapper, so none of them links the backend.
omnimapper_add_test(lidar_odometry_test SOURCES lidar_odometry_test.cpp
                    LIBS omnimapper::plugin_lidar_odometry GTest::gmock LABELS unit)
omnimapper_add_test(pointcloud_map_test SOURCES pointcloud_map_test.cpp
                    LIBS omnimapper::plugin_pointcloud_map GTest::gmock LABELS unit)
omnimapper_add_test(lidar_odometry_kitti_test SOURCES lidar_odometry_kitti_test.cpp
                    LIBS omnimapper::plugin_lidar_odometry omnimapper::registration LABELS dataset)
omnimapper_add_test(icp_3d_test SOURCES icp_3d_test.cpp
                    LIBS omnimapper::plugin_icp_3d GTest::gmock LABELS unit)
