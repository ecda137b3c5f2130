omnimapper_add_plugin(g2o_graph SOURCES g2o_graph_reader.cpp g2o_graph_plugins.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io)
