# omnimapper::report: the self-contained HTML pages (run report, comparison
# report) built from a run's output folder; the runner writes one at the end
# of every run, `omnimapper report` on demand. nlohmann-json reads summary.json;
# registration reads point-cloud maps (PCL stays inside its cloud_io.cpp).
omnimapper_add_library(report
  SOURCES
    html_page.cpp
    top_view.cpp
    run_report.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS omnimapper::io omnimapper::eval omnimapper::registration nlohmann_json::nlohmann_json)
