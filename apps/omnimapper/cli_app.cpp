#include "cli_app.h"

#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>

namespace omnimapper::apps {

int runCommandLine(int argc, char** argv, const AddCommands& add_commands) {
  CLI::App app{"OmniMapper: modular, multimodal SLAM on a factor graph"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "omnimapper " OMNIMAPPER_VERSION);
  int exit_code = 0;
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug logging (solver reports)");
  app.parse_complete_callback([&verbose]() {
    if (verbose) spdlog::set_level(spdlog::level::debug);
  });
  add_commands(app, &exit_code);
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

}  // namespace omnimapper::apps
