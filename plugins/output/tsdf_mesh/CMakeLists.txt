# tsdf_mesh: Open3D (Debian's libopen3d-dev) linked PRIVATELY and included
# only by tsdf_mesh_output.cpp; the public header uses core types.
omnimapper_add_plugin(tsdf_mesh SOURCES tsdf_mesh_output.cpp
  PUBLIC_DEPS omnimapper::core PRIVATE_DEPS omnimapper::io Open3D::Open3D)
