omnimapper_add_library(io
  SOURCES
    graph_file.cpp
    atomic_file.cpp
  PUBLIC_DEPS omnimapper::core
  PRIVATE_DEPS yaml-cpp ZLIB::ZLIB)
