// omnimapper: the command-line front end, built as the module
// libomnimapper_cli.so that the `omnimapper` launcher (launcher.cpp) loads.
// It links only core, backend, io, eval, runner and the plugins without heavy
// dependencies (plugin_groups.h); the PCL, OpenCV and Open3D plugins are
// plugin modules loaded when a config names their types (plugin_catalog.h),
// and the commands that need the simulator or the 3D registration library
// live in the tools module (tool_commands.h).
#include "cli_app.h"
#include "commands.h"
#include "tool_commands.h"

// The module's one entry point; the launcher calls it with its own argv.
extern "C" __attribute__((visibility("default"))) int omnimapper_cli_main(int argc, char** argv) {
  return omnimapper::apps::runCommandLine(argc, argv, [argc, argv](CLI::App& app, int* exit_code) {
    omnimapper::apps::registerOptimizeCommand(app, exit_code);
    omnimapper::apps::registerEvalCommand(app, exit_code);
    omnimapper::apps::registerRunCommand(app, exit_code);
    omnimapper::apps::registerCompareCommand(app, exit_code);
    omnimapper::apps::registerPluginsCommand(app, exit_code);
    omnimapper::apps::registerReportCommand(app, exit_code);
    omnimapper::apps::registerToolCommandStubs(app, argc, argv, exit_code);
  });
}
