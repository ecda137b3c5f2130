# omnimapper::report: the self-contained HTML pages (run report, comparison
# report) built from a run's output folder; the runner writes one at the end
# of every run, `omnimapper report` on demand. nlohmann-json reads summary.json;
# map_cloud.cpp reads the point-cloud maps without PCL (the report is written
# at the end of every run, so PCL would otherwise load into every run).
omnimapper_add_library(report
  SOURCES
    html_page.cpp
    top_view.cpp
    run_report.cpp
    map_cloud.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS omnimapper::io omnimapper::eval nlohmann_json::nlohmann_json)
