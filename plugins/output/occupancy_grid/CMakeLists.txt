omnimapper_add_plugin(occupancy_grid
  SOURCES occupancy_grid.cpp occupancy_grid_output.cpp png_writer.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io ZLIB::ZLIB)
