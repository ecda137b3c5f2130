omnimapper_add_plugin(graph SOURCES graph_output.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io)
