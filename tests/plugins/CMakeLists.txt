# The plugins' tests (tests mirror the module folders: plugins/ here). The
# newer ones use a FakeMapperContext and link no backend; the older ones still
# drive a real Mapper.
# <plugin>_test.cpp tests omnimapper::plugin_<plugin> alone.
foreach(plugin lidar_odometry pointcloud_map icp_3d rgbd_odometry)
  omnimapper_add_test(${plugin}_test SOURCES ${plugin}_test.cpp
                      LIBS omnimapper::plugin_${plugin} GTest::gmock LABELS unit)
endforeach()
omnimapper_add_test(rgbd_loop_closure_test SOURCES rgbd_loop_closure_test.cpp
                    LIBS omnimapper::plugin_rgbd_odometry GTest::gmock LABELS unit)
omnimapper_add_test(tsdf_mesh_test SOURCES tsdf_mesh_test.cpp
                    LIBS omnimapper::plugin_tsdf_mesh omnimapper::plugin_pointcloud_map GTest::gmock
                    LABELS unit)
omnimapper_add_test(lidar_odometry_kitti_test SOURCES lidar_odometry_kitti_test.cpp
                    LIBS omnimapper::plugin_lidar_odometry omnimapper::registration LABELS dataset)

# Plugin tests moved from tests/run (some still drive a real Mapper, hence the backend).
omnimapper_add_test(csv_log_reader_test SOURCES csv_log_reader_test.cpp
                    LIBS omnimapper::plugin_csv_log omnimapper::io GTest::gmock LABELS unit)
omnimapper_add_test(odometry_plugin_test SOURCES odometry_plugin_test.cpp
                    LIBS omnimapper::plugin_odometry omnimapper::io omnimapper::backend GTest::gmock
                    LABELS unit)
omnimapper_add_test(gps_plugin_test SOURCES gps_plugin_test.cpp
                    LIBS omnimapper::plugin_gps omnimapper::io omnimapper::backend GTest::gmock
                    LABELS unit)
omnimapper_add_test(output_plugins_test SOURCES output_plugins_test.cpp
                    LIBS omnimapper::plugin_trajectory omnimapper::plugin_graph omnimapper::io
                         omnimapper::backend GTest::gmock
                    LABELS unit)
omnimapper_add_test(occupancy_grid_test SOURCES occupancy_grid_test.cpp
                    LIBS omnimapper::plugin_occupancy_grid omnimapper::backend ZLIB::ZLIB
                         GTest::gmock
                    LABELS unit)
omnimapper_add_test(builtin_plugins_test SOURCES builtin_plugins_test.cpp
                    LIBS omnimapper::plugins GTest::gmock LABELS unit)
omnimapper_add_test(scan_matcher_2d_test SOURCES scan_matcher_2d_test.cpp
                    LIBS omnimapper::plugin_scan_matcher_2d omnimapper::plugin_odometry
                         omnimapper::plugin_trajectory
                         omnimapper::backend GTest::gmock
                    LABELS unit)
# Plugins against the test-only FakeMapperContext: links no backend (no Ceres).
omnimapper_add_test(plugin_context_test SOURCES plugin_context_test.cpp
                    LIBS omnimapper::plugin_gps omnimapper::plugin_odometry
                         omnimapper::plugin_scan_matcher_2d omnimapper::plugin_rgbd_odometry
                         omnimapper::io GTest::gmock
                    LABELS unit)
# docs/plugins/<type>.md must hold the table generated from each type's ParamSchema.
omnimapper_add_test(plugin_docs_test USES_SOURCE_TREE SOURCES plugin_docs_test.cpp
                    LIBS omnimapper::plugins GTest::gmock LABELS unit)
# The simulated campus lidar loop end to end (simulates 929 scans, runs twice: minutes).
omnimapper_add_test(lidar_sim_loop_test USES_SOURCE_TREE SOURCES lidar_sim_loop_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::sim omnimapper::eval
                         omnimapper::io LABELS slow)
omnimapper_add_test(imu_preintegration_plugin_test SOURCES imu_preintegration_plugin_test.cpp
                    LIBS omnimapper::plugin_imu_preintegration omnimapper::backend GTest::gmock
                    LABELS unit)
# plane_landmarks, plane_relations and the landmarks output (issue 11, part B).
omnimapper_add_test(plane_landmarks_test SOURCES plane_landmarks_test.cpp
                    LIBS omnimapper::plugin_plane_landmarks GTest::gmock LABELS unit)
