// The subcommands of the omnimapper CLI. Each registers itself on the app and
// returns the callback's exit code through `exit_code`.
#pragma once

#include <CLI/CLI.hpp>

namespace omnimapper::apps {

/// Each register function adds one subcommand; the subcommand's callback
/// stores its process exit code in *exit_code.
void registerOptimizeCommand(CLI::App& app, int* exit_code);
void registerGenerateGraphCommand(CLI::App& app, int* exit_code);
void registerEvalCommand(CLI::App& app, int* exit_code);
void registerRunCommand(CLI::App& app, int* exit_code);
void registerPerturbOdometryCommand(CLI::App& app, int* exit_code);
void registerSimulateCommand(CLI::App& app, int* exit_code);
void registerCompareCommand(CLI::App& app, int* exit_code);
void registerPluginsCommand(CLI::App& app, int* exit_code);
void registerRegisterCommand(CLI::App& app, int* exit_code);
void registerReportCommand(CLI::App& app, int* exit_code);

}  // namespace omnimapper::apps
