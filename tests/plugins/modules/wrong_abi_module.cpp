// A module from "another OmniMapper": its ABI record says plugin ABI
// kPluginAbiVersion + 1 and OmniMapper 9.9.9. Its register function must
// never run (it would abort the test).
#include <cstdlib>

#include "omnimapper/core/plugin/plugin_module.h"

extern "C" __attribute__((visibility("default"))) const omnimapper::core::PluginModuleAbi*
omnimapper_plugin_abi() {
  static omnimapper::core::PluginModuleAbi abi = [] {
    omnimapper::core::PluginModuleAbi a = omnimapper::core::thisBuildPluginAbi();
    a.abi_version = omnimapper::core::kPluginAbiVersion + 1;
    a.omnimapper_version = "9.9.9";
    return a;
  }();
  return &abi;
}

extern "C" __attribute__((visibility("default"))) void omnimapper_register_plugins(
    omnimapper::core::PluginRegistry* /*registry*/, omnimapper::core::Status* /*status*/) {
  std::abort();
}
