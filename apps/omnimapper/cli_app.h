// The one command-line front end both command modules run: the CLI11 app with
// the global flags (-v, --version), the module's commands, and the exception
// and parse-error handling that turns them into a message and an exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace omnimapper::apps {

/// Adds a module's subcommands to `app`; each stores its exit code in *exit_code.
using AddCommands = std::function<void(CLI::App& app, int* exit_code)>;

/// Parses argv (the program's own, unchanged) and runs the chosen command.
/// Returns the process exit code.
int runCommandLine(int argc, char** argv, const AddCommands& add_commands);

}  // namespace omnimapper::apps
