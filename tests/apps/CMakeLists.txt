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
# Issue 14: the reproductions of the hostile-input sweep that live in the CLI.
omnimapper_add_test(reliability_cli_test USES_CLI SOURCES reliability_cli_test.cpp
                    LIBS GTest::gmock LABELS unit)
# The Intel log with one corrupted odometry field (the issue's own reproduction).
omnimapper_add_test(reliability_dataset_test USES_CLI SOURCES reliability_dataset_test.cpp
                    LIBS GTest::gmock LABELS dataset)
# The launcher: --version without the command module, a missing module.
omnimapper_add_test(launcher_test USES_CLI SOURCES launcher_test.cpp LIBS GTest::gmock LABELS unit)
