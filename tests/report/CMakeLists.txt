# Tests of omnimapper::report (no browser; report_browser_test in tests/apps loads the pages).
omnimapper_add_test(html_page_test SOURCES html_page_test.cpp LIBS omnimapper::report LABELS unit)
omnimapper_add_test(run_report_test SOURCES run_report_test.cpp
                    LIBS omnimapper::report omnimapper::runner omnimapper::eval omnimapper::io
                         nlohmann_json::nlohmann_json
                    LABELS unit)
# The report's PCL-free PCD/PLY reader (private header, hence src/report).
omnimapper_add_test(map_cloud_test SOURCES map_cloud_test.cpp
                    LIBS omnimapper::report omnimapper::plugin_pointcloud_map GTest::gmock
                    LABELS unit)
target_include_directories(map_cloud_test PRIVATE ${PROJECT_SOURCE_DIR}/src/report)
