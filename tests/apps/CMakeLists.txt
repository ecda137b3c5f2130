# End-to-end tests of the omnimapper executable (the real binary, found through
# the build, not the working directory).
if(TARGET omnimapper)
  omnimapper_add_test(laser2d_dataset_test SOURCES laser2d_dataset_test.cpp LABELS dataset)
  target_compile_definitions(laser2d_dataset_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>"
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(laser2d_dataset_test omnimapper)
endif()
if(TARGET omnimapper)
  omnimapper_add_test(sim_pipeline_test SOURCES sim_pipeline_test.cpp LABELS unit)
  target_compile_definitions(sim_pipeline_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>"
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(sim_pipeline_test omnimapper)
endif()
if(TARGET omnimapper)
  omnimapper_add_test(perturb_odometry_test SOURCES perturb_odometry_test.cpp
                      LIBS omnimapper::io GTest::gmock LABELS unit)
  target_compile_definitions(perturb_odometry_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>")
  add_dependencies(perturb_odometry_test omnimapper)
endif()
if(TARGET omnimapper)
  # Issue 14: the reproductions of the hostile-input sweep that live in the CLI.
  omnimapper_add_test(reliability_cli_test SOURCES reliability_cli_test.cpp
                      LIBS GTest::gmock LABELS unit)
  target_compile_definitions(reliability_cli_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>")
  add_dependencies(reliability_cli_test omnimapper)
  # The Intel log with one corrupted odometry field (the issue's own reproduction).
  omnimapper_add_test(reliability_dataset_test SOURCES reliability_dataset_test.cpp
                      LIBS GTest::gmock LABELS dataset)
  target_compile_definitions(reliability_dataset_test PRIVATE
                             OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>"
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(reliability_dataset_test omnimapper)
endif()
