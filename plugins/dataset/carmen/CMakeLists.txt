omnimapper_add_plugin(carmen SOURCES carmen_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io)
