omnimapper_add_plugin(gps SOURCES gps_plugin.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io)
