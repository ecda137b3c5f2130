# PCL reads the PCD files in pcd_sequence_reader.cpp only; the public header uses core types.
omnimapper_add_plugin(pcd_sequence SOURCES pcd_sequence_reader.cpp
  PUBLIC_DEPS omnimapper::core omnimapper::io
  PRIVATE_DEPS pcl_common pcl_io)
