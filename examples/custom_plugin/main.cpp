// custom_plugin_example: a program that adds its own plugin (a compass, see
// compass_plugin.h) to OmniMapper's built-in ones and runs a mapping job
// from a YAML config through the library's run loop -- what `omnimapper run`
// does, plus one registration call.
//
//   omnimapper_custom_plugin CONFIG [--output DIR]
//
// Exit code 0 when the run succeeded; the summary is printed.
#include <cstdio>
#include <iostream>
#include <string>

#include "compass_plugin.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/run_mapping.h"

namespace om = omnimapper;

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--output")) {
    std::fprintf(stderr, "usage: %s CONFIG [--output DIR]\n", argv[0]);
    return 2;
  }
  // 1. The registry: OmniMapper's plugins, then ours.
  om::core::PluginRegistry registry;
  if (auto s = om::plugins::registerBuiltinPlugins(registry); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  if (auto s = compass_example::registerCompassPlugin(registry); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  // 2. The config names our plugin by its type, "compass", like any other.
  auto config = om::io::loadConfig(argv[1]);
  if (!config) {
    std::fprintf(stderr, "%s\n", config.error().c_str());
    return 1;
  }
  if (argc == 4) config->output.dir = argv[3];
  // 3. The library's run loop.
  auto summary = om::runner::runMapping(*config, registry);
  if (!summary) {
    std::fprintf(stderr, "%s\n", summary.error().c_str());
    return 1;
  }
  std::cout << om::runner::formatSummary(*summary);
  return summary->status ? 0 : 1;
}
