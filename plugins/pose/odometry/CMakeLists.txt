omnimapper_add_plugin(odometry SOURCES odometry_plugin.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io omnimapper::plugin_csv_log)
