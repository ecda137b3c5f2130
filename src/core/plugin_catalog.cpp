// The manifest of the stock plugin modules and on-demand loading
// (plugin_catalog.h). The manifest is a text file the build generates; it is
// still parsed strictly (kind word, three fields), because an installed tree
// can be edited or half-copied, and a wrong line should name itself rather
// than make a type silently unknown.
#include "omnimapper/core/plugin/plugin_catalog.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>

#include "omnimapper/core/plugin/plugin_module.h"

namespace omnimapper::core {

namespace {
constexpr const char* kKindWords[] = {"measurement", "pose", "output",
                                      "dataset"};  // PluginKind order
}  // namespace

const char* pluginKindWord(PluginKind kind) { return kKindWords[static_cast<int>(kind)]; }

std::optional<PluginKind> parsePluginKindWord(const std::string& word) {
  for (PluginKind kind : kPluginKinds) {
    if (word == pluginKindWord(kind)) return kind;
  }
  return std::nullopt;
}

Result<PluginCatalog> PluginCatalog::open(const std::filesystem::path& folder) {
  const std::filesystem::path file = folder / kPluginManifestName;
  std::ifstream in(file);
  if (!in) {
    return Status::Error("the stock plugin modules are missing: cannot read " + file.string() +
                         " (it is built and installed with the modules; "
                         "OMNIMAPPER_PLUGIN_DIR names another folder)");
  }
  PluginCatalog catalog;
  catalog.folder_ = folder;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string kind_word, type, module, extra;
    if (!(fields >> kind_word)) continue;  // blank or comment
    const auto where = [&]() { return file.string() + ":" + std::to_string(number) + ": "; };
    if (!(fields >> type >> module) || (fields >> extra)) {
      return Status::Error(where() + "expected '<kind> <type> <module file>', got '" + line + "'");
    }
    const std::optional<PluginKind> kind = parsePluginKindWord(kind_word);
    if (!kind) {
      return Status::Error(where() + "unknown kind '" + kind_word +
                           "'; expected measurement, pose, output or dataset");
    }
    if (module.find('/') != std::string::npos) {
      return Status::Error(where() + "module '" + module +
                           "' must be a file name in the manifest's folder");
    }
    for (const Entry& e : catalog.entries_) {
      if (e.kind == *kind && e.type == type) {
        return Status::Error(where() + "type '" + type + "' is listed twice");
      }
    }
    catalog.entries_.push_back({*kind, type, folder / module});
  }
  return catalog;
}

const PluginCatalog::Entry* PluginCatalog::find(const std::string& type) const {
  for (const Entry& e : entries_) {
    if (e.type == type) return &e;
  }
  return nullptr;
}

std::string PluginCatalog::canonicalKey(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
  return ec ? path.lexically_normal().string() : canonical.string();
}

Status PluginCatalog::loadStock(const std::filesystem::path& module, PluginRegistry& registry) {
  const std::string key = canonicalKey(module);
  if (loaded_.count(key) != 0) return Status::Ok();
  auto loaded = loadPluginModule(module, registry);
  if (!loaded.ok()) return loaded.status();
  loaded_.insert(key);
  return Status::Ok();
}

Status PluginCatalog::ensureType(const std::string& type, PluginRegistry& registry) {
  for (PluginKind kind : kPluginKinds) {
    const std::vector<std::string> known = registry.types(kind);
    if (std::binary_search(known.begin(), known.end(), type)) return Status::Ok();
  }
  const Entry* entry = find(type);
  if (entry == nullptr) return Status::Ok();
  if (Status s = loadStock(entry->module, registry); !s) return s;
  const std::vector<std::string> now = registry.types(entry->kind);
  if (!std::binary_search(now.begin(), now.end(), type)) {
    return Status::Error("plugin module '" + entry->module.string() + "' does not register " +
                         pluginKindName(entry->kind) + " '" + type + "', which " +
                         (folder_ / kPluginManifestName).string() +
                         " says it provides (a stale manifest: rebuild or reinstall)");
  }
  return Status::Ok();
}

Status PluginCatalog::loadAll(PluginRegistry& registry) {
  std::vector<std::filesystem::path> modules;
  for (const Entry& e : entries_) {
    if (std::find(modules.begin(), modules.end(), e.module) == modules.end()) {
      modules.push_back(e.module);
    }
  }
  for (const auto& m : modules) {
    if (Status s = loadStock(m, registry); !s) return s;
  }
  return Status::Ok();
}

Status PluginCatalog::loadUserModule(const std::filesystem::path& path, PluginRegistry& registry) {
  const std::string key = canonicalKey(path);
  if (loaded_.count(key) != 0) return Status::Ok();
  auto loaded = loadPluginModule(path, registry);
  if (!loaded.ok()) return loaded.status();
  loaded_.insert(key);
  for (const auto& [kind, type] : loaded->types) {
    if (const Entry* stock = find(type)) {
      return Status::Error("plugin module '" + path.string() + "' registers " +
                           pluginKindName(kind) + " '" + type + "', a type of the stock module " +
                           stock->module.filename().string() +
                           "; give the plugin another type name");
    }
  }
  return Status::Ok();
}

std::vector<std::string> availableTypes(const PluginRegistry& registry,
                                        const PluginCatalog& catalog, PluginKind kind) {
  std::vector<std::string> out = registry.types(kind);
  for (const PluginCatalog::Entry& e : catalog.entries()) {
    if (e.kind == kind) out.push_back(e.type);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace omnimapper::core
