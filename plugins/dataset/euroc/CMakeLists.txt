omnimapper_add_plugin(euroc SOURCES euroc_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io)
