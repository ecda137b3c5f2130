#include "omnimapper/runner/config_plugins.h"

#include <string>
#include <vector>

namespace omnimapper::runner {

namespace {

std::string at(const io::Config& config, int line) {
  const std::string file = config.file.empty() ? std::string("config") : config.file.string();
  return line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
}

}  // namespace

core::Status loadConfigPlugins(const io::Config& config, core::PluginRegistry& registry,
                               core::PluginCatalog& catalog) {
  // User modules first: the types the config names may be theirs, and a
  // clash with a stock type is reported against the user's entry.
  for (std::size_t k = 0; k < config.plugin_modules.size(); ++k) {
    const io::PluginModuleConfig& m = config.plugin_modules[k];
    if (core::Status s = catalog.loadUserModule(m.path, registry); !s) {
      return core::Status::Error(at(config, m.line) + "plugin_modules[" + std::to_string(k) +
                                 "]: " + s.message());
    }
  }
  struct Named {
    std::string key;
    const std::string* type;
    int line;
  };
  std::vector<Named> named;
  named.push_back({"dataset", &config.dataset.type, config.dataset.line});
  for (std::size_t k = 0; k < config.extra_datasets.size(); ++k) {
    named.push_back({"datasets[" + std::to_string(k + 1) + "]", &config.extra_datasets[k].type,
                     config.extra_datasets[k].line});
  }
  for (std::size_t k = 0; k < config.plugins.size(); ++k) {
    named.push_back(
        {"plugins[" + std::to_string(k) + "]", &config.plugins[k].type, config.plugins[k].line});
  }
  for (std::size_t k = 0; k < config.output.plugins.size(); ++k) {
    named.push_back({"output.plugins[" + std::to_string(k) + "]", &config.output.plugins[k].type,
                     config.output.plugins[k].line});
  }
  for (const Named& n : named) {
    if (core::Status s = catalog.ensureType(*n.type, registry); !s) {
      return core::Status::Error(at(config, n.line) + n.key + " (type " + *n.type +
                                 "): " + s.message());
    }
  }
  return core::Status::Ok();
}

}  // namespace omnimapper::runner
