omnimapper_add_library(eval
  SOURCES
    statistics.cpp
    association.cpp
    alignment.cpp
    ape.cpp
    rpe.cpp
    kitti_drift.cpp
    relation_error.cpp
    svg_plot.cpp
    evaluation.cpp
    json_report.cpp
  # json_report.h names nlohmann::ordered_json (json_fwd.hpp), hence public.
  PUBLIC_DEPS omnimapper::core nlohmann_json::nlohmann_json)
