// The plugins and dataset readers that ship with OmniMapper, registered in
// one call (target omnimapper::plugins). A program that adds its own plugins
// calls this first, then its own register functions, then loads the config:
//
//   core::PluginRegistry registry;
//   if (auto s = plugins::registerBuiltinPlugins(registry); !s) ...
//   registerMyPlugin(registry);
//
// Registers the four groups of plugin_groups.h (`omnimapper plugins` lists
// the types). (The null motion model is part of the Mapper:
// mapper.null_motion in the config.) The `omnimapper` program loads the heavy
// groups as plugin modules instead (core/plugin/plugin_catalog.h).
#pragma once

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::plugins {

/// Error when one of the names is already registered in `registry`.
core::Status registerBuiltinPlugins(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
