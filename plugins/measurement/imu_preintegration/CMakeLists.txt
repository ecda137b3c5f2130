omnimapper_add_plugin(imu_preintegration SOURCES imu_preintegration_plugin.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::plugin_euroc)
