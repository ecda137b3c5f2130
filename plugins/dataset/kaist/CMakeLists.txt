omnimapper_add_plugin(kaist SOURCES kaist_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io)
