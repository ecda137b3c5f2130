# Tests of issue 3 outside the core: the YAML config, the csv_log reader, the
# built-in plugins, the run loop (in-process) and `omnimapper run` end to end.
omnimapper_add_test(config_test SOURCES config_test.cpp
                    LIBS omnimapper::io GTest::gmock LABELS unit)
# config_test checks docs/config.md against the parser's keys.
target_compile_definitions(config_test PRIVATE OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
omnimapper_add_test(csv_log_reader_test SOURCES csv_log_reader_test.cpp
                    LIBS omnimapper::io GTest::gmock LABELS unit)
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
omnimapper_add_test(run_mapping_test SOURCES run_mapping_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::io GTest::gmock
                    LABELS unit)
if(TARGET omnimapper)
  # Runs the real binary; its path comes from the build, not the working directory.
  omnimapper_add_test(run_e2e_test SOURCES run_e2e_test.cpp
                      LIBS omnimapper::io GTest::gmock LABELS unit)
  target_compile_definitions(run_e2e_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>")
  add_dependencies(run_e2e_test omnimapper)
endif()
omnimapper_add_test(scan_matcher_2d_test SOURCES scan_matcher_2d_test.cpp
                    LIBS omnimapper::plugin_scan_matcher_2d omnimapper::plugin_odometry
                         omnimapper::backend GTest::gmock
                    LABELS unit)
# compare_test runs the bundled example configs on configs/data (source tree).
omnimapper_add_test(compare_test SOURCES compare_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins GTest::gmock LABELS unit)
target_compile_definitions(compare_test PRIVATE OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
omnimapper_add_test(rgbd_odometry_test SOURCES rgbd_odometry_test.cpp
                    LIBS omnimapper::plugin_rgbd_odometry GTest::gmock LABELS unit)
# Plugins against the test-only FakeMapperContext: links no backend (no Ceres).
omnimapper_add_test(plugin_context_test SOURCES plugin_context_test.cpp
                    LIBS omnimapper::plugin_gps omnimapper::plugin_odometry
                         omnimapper::plugin_scan_matcher_2d omnimapper::plugin_rgbd_odometry
                         omnimapper::io GTest::gmock
                    LABELS unit)
# docs/plugins/<type>.md must hold the table generated from each type's ParamSchema.
omnimapper_add_test(plugin_docs_test SOURCES plugin_docs_test.cpp
                    LIBS omnimapper::plugins GTest::gmock LABELS unit)
target_compile_definitions(plugin_docs_test PRIVATE OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET omnimapper)
  omnimapper_add_test(plugins_command_test SOURCES plugins_command_test.cpp
                      LIBS omnimapper::plugins GTest::gmock LABELS unit)
  target_compile_definitions(plugins_command_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>")
  add_dependencies(plugins_command_test omnimapper)
endif()
