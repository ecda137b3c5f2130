omnimapper_add_plugin(trajectory SOURCES trajectory_output.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io)
