// PluginCatalog: which plugin module provides which type, so a program loads
// a module only when a config or a command names one of its types.
//
// The catalog reads a manifest, plugin_modules.manifest, that the build
// writes beside the stock modules (by loading each module once, so the list
// is what the modules really register) and installs with them. One line per
// type, blank lines and `#` comments ignored:
//
//   <kind> <type> <module file name>      e.g.  output tsdf_mesh libomnimapper_module_open3d.so
//
// kind is measurement, pose, output or dataset (PluginKind). Module file
// names are relative to the manifest's folder.
//
// The catalog also remembers every module it loaded (stock or a user's, by
// canonical path), so loading one twice is a no-op, and refuses a user
// module that registers a type a stock module provides.
//
// Thread-safety: none; use from the thread that configures the run.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::core {

/// The manifest's file name, in the modules' folder.
inline constexpr char kPluginManifestName[] = "plugin_modules.manifest";

/// "measurement", "pose", "output", "dataset": the manifest's kind words.
const char* pluginKindWord(PluginKind kind);
/// The inverse of pluginKindWord; nullopt for another word.
std::optional<PluginKind> parsePluginKindWord(const std::string& word);

class PluginCatalog {
 public:
  struct Entry {
    PluginKind kind;
    std::string type;
    std::filesystem::path module;  ///< absolute (manifest folder / file name)
  };

  /// An empty catalog: no stock modules (user modules can still be loaded).
  PluginCatalog() = default;

  /// Reads `folder`/plugin_modules.manifest. A missing manifest is an error
  /// naming the path ("the stock plugin modules are missing: ..."); a
  /// malformed line names the file, the line number and what was expected.
  static Result<PluginCatalog> open(const std::filesystem::path& folder);

  /// Every manifest entry, in file order.
  const std::vector<Entry>& entries() const { return entries_; }
  /// The entry of `type` of any kind; null when no stock module provides it.
  const Entry* find(const std::string& type) const;
  /// The folder the manifest was read from (empty for the empty catalog).
  const std::filesystem::path& folder() const { return folder_; }

  /// Makes `type` available in `registry`: nothing to do when it is already
  /// registered or no stock module provides it (the registry's own
  /// unknown-type error then lists the known types); otherwise loads the
  /// module of its manifest entry. Errors are loadPluginModule's, plus
  /// "module M does not register T" when the manifest is stale.
  Status ensureType(const std::string& type, PluginRegistry& registry);

  /// Loads every stock module (for `omnimapper plugins --describe`-style
  /// listings that must see all types).
  Status loadAll(PluginRegistry& registry);

  /// Loads a user's module. Besides loadPluginModule's errors: a type that a
  /// stock module provides is refused ("registers 'T', a type of the stock
  /// module M"); types already in the registry are the registry's error.
  Status loadUserModule(const std::filesystem::path& path, PluginRegistry& registry);

 private:
  Status loadStock(const std::filesystem::path& module, PluginRegistry& registry);
  static std::string canonicalKey(const std::filesystem::path& path);

  std::filesystem::path folder_;
  std::vector<Entry> entries_;
  std::set<std::string> loaded_;  ///< canonical paths of loaded modules
};

/// Every type a program can use: the registry's plus the catalog's, sorted and
/// unique, for one kind (what `omnimapper plugins` lists without loading).
std::vector<std::string> availableTypes(const PluginRegistry& registry,
                                        const PluginCatalog& catalog, PluginKind kind);

}  // namespace omnimapper::core
