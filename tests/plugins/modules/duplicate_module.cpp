// A user module that registers a type of a stock module ("tsdf_mesh", an
// output plugin of libomnimapper_module_open3d.so): the catalog refuses it.
#include <memory>
#include <string>

#include "omnimapper/core/plugin/plugin_module.h"

namespace {

omnimapper::core::Status registerClash(omnimapper::core::PluginRegistry& registry) {
  return registry.registerOutputPlugin(
      "tsdf_mesh",
      [](const std::string&, const omnimapper::core::ParameterMap&)
          -> omnimapper::core::Result<std::unique_ptr<omnimapper::core::OutputPlugin>> {
        return omnimapper::core::Status::Error("not made in this test");
      });
}

}  // namespace

OMNIMAPPER_PLUGIN_MODULE(registerClash)
