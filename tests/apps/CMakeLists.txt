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
  # Headless Chromium on generated reports (skips when /usr/bin/chromium is missing).
  omnimapper_add_test(report_browser_test SOURCES report_browser_test.cpp
                      LIBS omnimapper::report nlohmann_json::nlohmann_json LABELS unit)
  target_compile_definitions(report_browser_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>"
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(report_browser_test omnimapper)
  omnimapper_add_test(report_dataset_test SOURCES report_dataset_test.cpp
                      LIBS nlohmann_json::nlohmann_json LABELS dataset)
  target_compile_definitions(report_dataset_test PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>"
                             OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(report_dataset_test omnimapper)
endif()
