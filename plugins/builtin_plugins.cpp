// Every stock plugin, statically linked: the four groups of plugin_groups.h.
// The `omnimapper` program does not use this (it links the first group and
// loads the other three as modules); programs linking omnimapper::plugins do.
#include "omnimapper/plugins/builtin_plugins.h"

#include "omnimapper/plugins/plugin_groups.h"

namespace omnimapper::plugins {

core::Status registerBuiltinPlugins(core::PluginRegistry& registry) {
  using Register = core::Status (*)(core::PluginRegistry&);
  const Register groups[] = {registerLinkedPlugins, registerPclPlugins, registerOpenCvPlugins,
                             registerOpen3dPlugins};
  for (Register r : groups) {
    if (core::Status s = r(registry); !s) return s;
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::plugins
