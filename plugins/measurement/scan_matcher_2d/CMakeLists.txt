omnimapper_add_plugin(scan_matcher_2d SOURCES scan_matching_2d.cpp scan_matcher_2d.cpp
  PUBLIC_DEPS omnimapper::core)
find_package(Threads REQUIRED)
target_link_libraries(omnimapper_plugin_scan_matcher_2d PRIVATE Threads::Threads)
