# omnimapper::runner (and the YAML config it loads): the run loop in-process,
# `omnimapper run` end to end, compare, optimizeGraph, `omnimapper plugins`.
# The plugins' own tests are in tests/plugins.
omnimapper_add_test(config_test SOURCES config_test.cpp
                    LIBS omnimapper::io GTest::gmock LABELS unit)
# config_test checks docs/config.md against the parser's keys.
target_compile_definitions(config_test PRIVATE OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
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
# compare_test runs the bundled example configs on configs/data (source tree).
omnimapper_add_test(compare_test SOURCES compare_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins GTest::gmock LABELS unit)
target_compile_definitions(compare_test PRIVATE OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET omnimapper)
  omnimapper_add_test(plugins_command_test SOURCES plugins_command_test.cpp
                      LIBS omnimapper::plugins GTest::gmock LABELS unit)
  target_compile_definitions(plugins_command_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>")
  add_dependencies(plugins_command_test omnimapper)
endif()
omnimapper_add_test(optimize_graph_test SOURCES optimize_graph_test.cpp
                    LIBS omnimapper::runner omnimapper::sim LABELS unit)
# Issue 14: every reproduction of the hostile-input sweep, named after its case.
omnimapper_add_test(reliability_test SOURCES reliability_test.cpp
                    LIBS omnimapper::runner omnimapper::plugins omnimapper::io omnimapper::sim
                         omnimapper::plugin_carmen omnimapper::plugin_occupancy_grid
                         omnimapper::plugin_scan_matcher_2d GTest::gmock
                    LABELS unit)
