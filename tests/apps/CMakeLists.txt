# End-to-end tests of the omnimapper executable (the real binary, found through
# the build, not the working directory).
omnimapper_add_test(laser2d_dataset_test USES_CLI SOURCES laser2d_dataset_test.cpp LABELS dataset)
omnimapper_add_test(sim_pipeline_test USES_CLI SOURCES sim_pipeline_test.cpp LABELS unit)
omnimapper_add_test(perturb_odometry_test USES_CLI SOURCES perturb_odometry_test.cpp
                    LIBS omnimapper::io GTest::gmock LABELS unit)
# Headless Chromium on generated reports (skips when /usr/bin/chromium is missing).
omnimapper_add_test(report_browser_test USES_CLI SOURCES report_browser_test.cpp
                    LIBS omnimapper::report nlohmann_json::nlohmann_json LABELS unit)
omnimapper_add_test(report_dataset_test USES_CLI SOURCES report_dataset_test.cpp
                    LIBS nlohmann_json::nlohmann_json LABELS dataset)
