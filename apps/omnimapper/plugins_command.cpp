// `omnimapper plugins [--describe TYPE] [--module FILE]...`: the plugin and
// reader types by kind, or one type's parameter table (the Markdown table that
// docs/plugins/<type>.md holds, generated from the type's core::ParamSchema).
// An unknown type is an error with a did-you-mean suggestion (exit code 1).
// The list is the linked types plus the stock modules' manifest, so listing
// loads no module; describing a module's type loads that one module.
// --module loads a user's plugin module first (as `plugin_modules:` does).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "module_paths.h"
#include "omnimapper/core/base/suggest.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/plugin/plugin_catalog.h"
#include "omnimapper/plugins/plugin_groups.h"

namespace omnimapper::apps {

namespace {

void listTypes(const core::PluginRegistry& registry, const core::PluginCatalog& catalog) {
  for (core::PluginKind kind : core::kPluginKinds) {
    std::cout << core::pluginKindName(kind) << "s:";
    for (const std::string& type : core::availableTypes(registry, catalog, kind)) {
      std::cout << " " << type;
    }
    std::cout << "\n";
  }
}

int describeType(const core::PluginRegistry& registry, const core::PluginCatalog& catalog,
                 const std::string& type) {
  std::vector<std::string> all;
  for (const core::PluginCatalog::Entry& e : catalog.entries()) all.push_back(e.type);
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
  auto modules = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--describe", *type, "print the parameter table of TYPE")->type_name("TYPE");
  cmd->add_option("--module", *modules, "load this plugin module (.so) first; repeatable")
      ->type_name("FILE");
  cmd->callback([type, modules, exit_code]() {
    const auto fail = [exit_code](const std::string& message) {
      std::cerr << "omnimapper plugins: " << message << "\n";
      *exit_code = 1;
    };
    core::PluginRegistry registry;
    if (core::Status s = plugins::registerLinkedPlugins(registry); !s) return fail(s.message());
    auto catalog = openStockCatalog();
    if (!catalog.ok()) return fail(catalog.error());
    for (const std::string& m : *modules) {
      if (core::Status s = catalog->loadUserModule(m, registry); !s) {
        return fail("--module " + m + ": " + s.message());
      }
    }
    if (type->empty()) {
      listTypes(registry, *catalog);
      *exit_code = 0;
      return;
    }
    if (core::Status s = catalog->ensureType(*type, registry); !s) return fail(s.message());
    *exit_code = describeType(registry, *catalog, *type);
  });
}

}  // namespace omnimapper::apps
