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
  PUBLIC_DEPS omnimapper::core)
