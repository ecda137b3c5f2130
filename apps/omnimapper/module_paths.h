// Where the command modules and the stock plugin modules are: the folder of
// libomnimapper_cli.so (the build tree's apps/omnimapper, or
// lib/omnimapper/ when installed, the launcher's rule, launcher.cpp). The
// environment variable OMNIMAPPER_PLUGIN_DIR names another folder for the
// plugin modules and their manifest (tests, a relocated install).
#pragma once

#include <filesystem>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/plugin/plugin_catalog.h"

namespace omnimapper::apps {

inline constexpr char kToolsModuleName[] = "libomnimapper_cli_tools.so";

/// The folder of the command module this code is linked into (dladdr).
std::filesystem::path cliModuleFolder();

/// OMNIMAPPER_PLUGIN_DIR when set, else cliModuleFolder().
std::filesystem::path pluginModuleFolder();

/// The stock modules' catalog (core::PluginCatalog::open of pluginModuleFolder()).
core::Result<core::PluginCatalog> openStockCatalog();

}  // namespace omnimapper::apps
