omnimapper_add_plugin(csv_log SOURCES csv_log_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io)
