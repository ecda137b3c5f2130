omnimapper_add_library(io
  SOURCES
    graph_file.cpp
    atomic_file.cpp
    trajectory_file.cpp
    io_logger.cpp
    suggest.cpp
    yaml_map.cpp
    config.cpp
    config_sections.cpp
    config_format.cpp
    numeric_record.cpp
    carmen_log.cpp
    line_source.cpp
    order_policy.cpp
    pcd_header.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS yaml-cpp ZLIB::ZLIB BZip2::BZip2)
