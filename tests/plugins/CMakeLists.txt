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

# Plugin modules (core/plugin/plugin_module.h): four test modules (a user's
# module, one from "another version", a library without entry points, one
# reusing a stock type) and the build's stock modules and manifest.
if(TARGET omnimapper_plugin_modules)
  foreach(m good wrong_abi no_entry duplicate)
    add_library(test_plugin_module_${m} MODULE modules/${m}_module.cpp)
    target_link_libraries(test_plugin_module_${m} PRIVATE omnimapper::core)
    set_target_properties(test_plugin_module_${m} PROPERTIES PREFIX "lib"
                          CXX_VISIBILITY_PRESET hidden)
    target_link_options(test_plugin_module_${m} PRIVATE "LINKER:--exclude-libs,ALL")
    omnimapper_set_warnings(test_plugin_module_${m})
  endforeach()
  target_compile_definitions(test_plugin_module_good PRIVATE
                             TEST_MODULE_TYPE="test_module_counter")
  set(omnimapper_test_module_defs
    TEST_GOOD_MODULE="$<TARGET_FILE:test_plugin_module_good>"
    TEST_WRONG_ABI_MODULE="$<TARGET_FILE:test_plugin_module_wrong_abi>"
    TEST_NO_ENTRY_MODULE="$<TARGET_FILE:test_plugin_module_no_entry>"
    TEST_DUPLICATE_MODULE="$<TARGET_FILE:test_plugin_module_duplicate>"
    TEST_STOCK_MODULE_DIR="${PROJECT_BINARY_DIR}/apps/omnimapper"
    TEST_PROJECT_VERSION="${PROJECT_VERSION}")
  omnimapper_add_test(plugin_module_test SOURCES plugin_module_test.cpp
                      LIBS omnimapper::runner omnimapper::io omnimapper::plugins
                           omnimapper::plugins_linked GTest::gmock
                      LABELS unit)
  target_compile_definitions(plugin_module_test PRIVATE ${omnimapper_test_module_defs})
  add_dependencies(plugin_module_test test_plugin_module_good test_plugin_module_wrong_abi
                   test_plugin_module_no_entry test_plugin_module_duplicate
                   omnimapper_plugin_modules)
  omnimapper_add_test(plugin_modules_cli_test USES_CLI
                      SOURCES plugin_modules_cli_test.cpp
                      LIBS GTest::gmock LABELS unit)
  if(TARGET plugin_modules_cli_test)
    target_compile_definitions(plugin_modules_cli_test PRIVATE ${omnimapper_test_module_defs})
    add_dependencies(plugin_modules_cli_test test_plugin_module_good test_plugin_module_wrong_abi)
  endif()
endif()
