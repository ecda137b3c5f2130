// The stock plugins that need Open3D (plugin_groups.h).
#include "omnimapper/plugins/plugin_groups.h"
#include "omnimapper/plugins/tsdf_mesh_output.h"

namespace omnimapper::plugins {

core::Status registerOpen3dPlugins(core::PluginRegistry& registry) {
  using Register = core::Status (*)(core::PluginRegistry&);
  // One line per plugin, so parallel additions merge cleanly.
  const Register all[] = {
      registerTsdfMeshOutput,
  };
  for (Register r : all) {
    if (core::Status s = r(registry); !s) return s;
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins
