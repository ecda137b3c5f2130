# omnimapper::runner (and the YAML config it loads): the run loop in-process,
# `omnimapper run` end to end, compare, optimizeGraph, `omnimapper plugins`.
# The plugins' own tests are in tests/plugins.
# config_test checks docs/config.md against the parser's keys.
omnimapper_add_test(config_test USES_SOURCE_TREE SOURCES config_test.cpp
                    LIBS omnimapper::io GTest::gmock LABELS unit)
omnimapper_add_test(run_mapping_test SOURCES run_mapping_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::io GTest::gmock
                    LABELS unit)
# Runs the real binary; its path comes from the build, not the working directory.
omnimapper_add_test(run_e2e_test USES_CLI SOURCES run_e2e_test.cpp
                    LIBS omnimapper::io GTest::gmock LABELS unit)
# compare_test runs the bundled example configs on configs/data (source tree).
omnimapper_add_test(compare_test USES_SOURCE_TREE SOURCES compare_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins GTest::gmock LABELS unit)
omnimapper_add_test(plugins_command_test USES_CLI SOURCES plugins_command_test.cpp
                    LIBS omnimapper::plugins GTest::gmock LABELS unit)
omnimapper_add_test(optimize_graph_test SOURCES optimize_graph_test.cpp
                    LIBS omnimapper::runner omnimapper::sim LABELS unit)
# The run summary's loop-closure precision / recall (a private runner header).
omnimapper_add_test(loop_closure_report_test SOURCES loop_closure_report_test.cpp
                    LIBS omnimapper::runner LABELS unit)
target_include_directories(loop_closure_report_test PRIVATE ${PROJECT_SOURCE_DIR}/src/runner)
# Issue 14: every reproduction of the hostile-input sweep, named after its case.
omnimapper_add_test(reliability_test SOURCES reliability_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::io omnimapper::sim
                         omnimapper::plugin_carmen omnimapper::plugin_occupancy_grid
                         omnimapper::plugin_scan_matcher_2d GTest::gmock
                    LABELS unit)
# Issue 12: EuRoC IMU + GNSS derived from its ground truth, through runMapping.
omnimapper_add_test(euroc_imu_gnss_dataset_test USES_SOURCE_TREE
                    SOURCES euroc_imu_gnss_dataset_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::plugin_euroc
                         omnimapper::sim GTest::gmock
                    LABELS dataset)
# Issue 12: configs/kaist_lidar_imu_gnss_fixed_lag.yaml (its IMU + GPS +
# encoders part) over a 600 s simulated KAIST run: flat RSS and a right estimate.
omnimapper_add_test(kaist_imu_fixed_lag_soak_test USES_SOURCE_TREE
                    SOURCES kaist_imu_fixed_lag_soak_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::sim
                    LABELS slow)
