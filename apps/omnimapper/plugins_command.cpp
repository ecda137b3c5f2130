// `omnimapper plugins [--describe TYPE]`: the registered plugin and reader
// types by kind, or one type's parameter table (the Markdown table that
// docs/plugins/<type>.md holds, generated from the type's core::ParamSchema).
// An unknown type is an error with a did-you-mean suggestion (exit code 1).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "omnimapper/core/base/suggest.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/builtin_plugins.h"

namespace omnimapper::apps {

namespace {

void listTypes(const core::PluginRegistry& registry) {
  for (core::PluginKind kind : core::kPluginKinds) {
    std::cout << core::pluginKindName(kind) << "s:";
    for (const std::string& type : registry.types(kind)) std::cout << " " << type;
    std::cout << "\n";
  }
}

int describeType(const core::PluginRegistry& registry, const std::string& type) {
  std::vector<std::string> all;
  bool found = false;
  for (core::PluginKind kind : core::kPluginKinds) {
    for (const std::string& known : registry.types(kind)) {
      all.push_back(known);
      if (known != type) continue;
      if (found) std::cout << "\n";
      found = true;
      std::cout << type << " (" << core::pluginKindName(kind) << ")\n\n";
      if (const core::ParamTable* table = registry.parameters(kind, type)) {
        std::cout << table->markdown();
      } else {
        std::cout << "no parameter table registered; see docs/plugins/" << type << ".md\n";
      }
    }
  }
  if (found) return 0;
  std::cerr << "omnimapper plugins: unknown type '" << type << "'";
  if (const std::string best = core::closestMatch(type, all); !best.empty()) {
    std::cerr << "; did you mean '" << best << "'?";
  }
  std::cerr << " (run `omnimapper plugins` for the list)\n";
  return 1;
}

}  // namespace

void registerPluginsCommand(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("plugins", "list the plugin types, or describe one's parameters");
  auto type = std::make_shared<std::string>();
  cmd->add_option("--describe", *type, "print the parameter table of TYPE")->type_name("TYPE");
  cmd->callback([type, exit_code]() {
    core::PluginRegistry registry;
    if (core::Status s = plugins::registerBuiltinPlugins(registry); !s) {
      std::cerr << "omnimapper plugins: " << s.message() << "\n";
      *exit_code = 1;
      return;
    }
    if (type->empty()) {
      listTypes(registry);
      *exit_code = 0;
    } else {
      *exit_code = describeType(registry, *type);
    }
  });
}

}  // namespace omnimapper::apps
