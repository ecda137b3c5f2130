// omnimapper_plugin_manifest OUT MODULE...: the build's generator of
// plugin_modules.manifest (core/plugin/plugin_catalog.h). It loads each stock
// module into an empty registry and writes one line per type the module
// registered, so the manifest cannot disagree with the modules. Exit code 1
// (and no output file) when a module does not load.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "omnimapper/core/plugin/plugin_catalog.h"
#include "omnimapper/core/plugin/plugin_module.h"

namespace om = omnimapper;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT MODULE...\n", argv[0]);
    return 2;
  }
  std::string text =
      "# The stock OmniMapper plugin modules: <kind> <type> <module file>, written by the build\n"
      "# (omnimapper_plugin_manifest); the program loads a module when a config names its type.\n";
  for (int k = 2; k < argc; ++k) {
    om::core::PluginRegistry registry;
    auto loaded = om::core::loadPluginModule(argv[k], registry);
    if (!loaded.ok()) {
      std::cerr << argv[0] << ": " << loaded.error() << "\n";
      return 1;
    }
    const std::string file = std::filesystem::path(argv[k]).filename().string();
    for (const auto& [kind, type] : loaded->types) {
      text += std::string(om::core::pluginKindWord(kind)) + " " + type + " " + file + "\n";
    }
  }
  const std::string out = argv[1];
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    if (!f) {
      std::cerr << argv[0] << ": cannot write " << tmp << "\n";
      return 1;
    }
  }
  if (std::rename(tmp.c_str(), out.c_str()) != 0) {
    std::cerr << argv[0] << ": cannot rename " << tmp << " to " << out << "\n";
    return 1;
  }
  return 0;
}
