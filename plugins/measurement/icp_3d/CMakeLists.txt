omnimapper_add_plugin(icp_3d
  SOURCES scan_context.cpp icp_3d.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::registration)
