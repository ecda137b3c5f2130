# Tests of omnimapper::report (no browser; report_browser_test in tests/apps loads the pages).
omnimapper_add_test(html_page_test SOURCES html_page_test.cpp LIBS omnimapper::report LABELS unit)
omnimapper_add_test(run_report_test SOURCES run_report_test.cpp
                    LIBS omnimapper::report omnimapper::runner omnimapper::eval omnimapper::io
                         nlohmann_json::nlohmann_json
                    LABELS unit)
