// omnimapper: the command-line front end, built as the module
// libomnimapper_cli.so that the `omnimapper` launcher (launcher.cpp) loads.
// Exceptions from the library's edges stop here and become an error message
// and a non-zero exit code.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.h"

// The module's one entry point; the launcher calls it with its own argv.
extern "C" __attribute__((visibility("default"))) int omnimapper_cli_main(int argc, char** argv) {
  CLI::App app{"OmniMapper: modular, multimodal SLAM on a factor graph"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "omnimapper " OMNIMAPPER_VERSION);
  int exit_code = 0;
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug logging (solver reports)");
  app.parse_complete_callback([&verbose]() {
    if (verbose) spdlog::set_level(spdlog::level::debug);
  });
  omnimapper::apps::registerOptimizeCommand(app, &exit_code);
  omnimapper::apps::registerEvalCommand(app, &exit_code);
  omnimapper::apps::registerGenerateGraphCommand(app, &exit_code);
  omnimapper::apps::registerRunCommand(app, &exit_code);
  omnimapper::apps::registerPerturbOdometryCommand(app, &exit_code);
  omnimapper::apps::registerSimulateCommand(app, &exit_code);
  omnimapper::apps::registerCompareCommand(app, &exit_code);
  omnimapper::apps::registerPluginsCommand(app, &exit_code);
  omnimapper::apps::registerRegisterCommand(app, &exit_code);
  omnimapper::apps::registerReportCommand(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "omnimapper: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
