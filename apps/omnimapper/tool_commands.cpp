// Both modules compile this file: the tools module for the descriptions, the
// main module for the stubs. Why a second module at all: simulate and register
// need OpenCV and PCL (~200 shared libraries with VTK and GDAL), which every
// other command would otherwise load at start-up.
#include "tool_commands.h"

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "module_paths.h"

namespace omnimapper::apps {

const char* toolCommandDescription(const char* name) {
  for (const ToolCommand& c : kToolCommands) {
    if (std::strcmp(c.name, name) == 0) return c.description;
  }
  std::cerr << "omnimapper: internal error: no tool command '" << name << "'\n";
  std::abort();
}

namespace {

int runToolsModule(int argc, char** argv) {
  const std::string path = (cliModuleFolder() / kToolsModuleName).string();
  void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (module == nullptr) {
    std::cerr << "omnimapper: error: cannot load the tools module " << path << ": " << dlerror()
              << "\n  (it is built and installed beside libomnimapper_cli.so)\n";
    return 1;
  }
  using Entry = int (*)(int, char**);
  auto entry = reinterpret_cast<Entry>(dlsym(module, "omnimapper_cli_tools_main"));
  if (entry == nullptr) {
    std::cerr << "omnimapper: error: " << path << " has no omnimapper_cli_tools_main\n";
    return 1;
  }
  // Kept loaded until exit, like the main module.
  return entry(argc, argv);
}

}  // namespace

void registerToolCommandStubs(CLI::App& app, int argc, char** argv, int* exit_code) {
  for (const ToolCommand& c : kToolCommands) {
    CLI::App* cmd = app.add_subcommand(c.name, c.description);
    // Everything after the command name is the tools module's to parse,
    // --help included.
    cmd->prefix_command();
    cmd->allow_extras();
    cmd->set_help_flag();
    cmd->callback([argc, argv, exit_code]() { *exit_code = runToolsModule(argc, argv); });
  }
}

}  // namespace omnimapper::apps
