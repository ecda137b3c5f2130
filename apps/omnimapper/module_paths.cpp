#include "module_paths.h"

#include <dlfcn.h>

#include <cstdlib>

namespace omnimapper::apps {

std::filesystem::path cliModuleFolder() {
  // dladdr on a function of this module gives the file the dynamic loader
  // opened, wherever the launcher found it (OMNIMAPPER_CLI_MODULE included).
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&cliModuleFolder), &info) == 0 ||
      info.dli_fname == nullptr) {
    return ".";
  }
  std::filesystem::path file(info.dli_fname);
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(file, ec);
  return (ec ? file : absolute).parent_path();
}

std::filesystem::path pluginModuleFolder() {
  if (const char* env = std::getenv("OMNIMAPPER_PLUGIN_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return cliModuleFolder();
}

core::Result<core::PluginCatalog> openStockCatalog() {
  return core::PluginCatalog::open(pluginModuleFolder());
}

}  // namespace omnimapper::apps
