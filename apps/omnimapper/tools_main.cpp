// The tools module (libomnimapper_cli_tools.so): the commands of
// tool_commands.h, parsed from the program's whole command line by the same
// front end as the main module (cli_app.h).
#include "cli_app.h"
#include "commands.h"

extern "C" __attribute__((visibility("default"))) int omnimapper_cli_tools_main(int argc,
                                                                                char** argv) {
  return omnimapper::apps::runCommandLine(argc, argv, [](CLI::App& app, int* exit_code) {
    omnimapper::apps::registerGenerateGraphCommand(app, exit_code);
    omnimapper::apps::registerPerturbOdometryCommand(app, exit_code);
    omnimapper::apps::registerSimulateCommand(app, exit_code);
    omnimapper::apps::registerRegisterCommand(app, exit_code);
  });
}
