// Loading the plugin modules a run config needs, before the run is built
// (runMapping takes the registry as it is).
#pragma once

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/plugin/plugin_catalog.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/config.h"

namespace omnimapper::runner {

/// Makes every type `config` names available in `registry`:
/// 1. loads the config's `plugin_modules` in order (catalog.loadUserModule);
/// 2. for each type the config names (dataset and extra datasets, plugins,
///    output plugins) that is not registered yet, loads the stock module
///    that provides it (catalog.ensureType).
/// A type that is still unknown afterwards is left to the run's own
/// "unknown type ...; known types: ..." error. Errors of step 1 name the
/// config file, the entry's line and key, e.g.
/// "run.yaml:4: plugin_modules[0]: plugin module '/x/libmy.so': no such file";
/// errors of step 2 name the key of the type, e.g. "run.yaml:12: output.plugins[1] (type
/// tsdf_mesh): ...".
core::Status loadConfigPlugins(const io::Config& config, core::PluginRegistry& registry,
                               core::PluginCatalog& catalog);

}  // namespace omnimapper::runner
