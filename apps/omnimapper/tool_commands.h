// The commands of the tools module (libomnimapper_cli_tools.so):
// generate-graph, perturb-odometry and simulate (omnimapper::sim, whose image
// writer links OpenCV) and register (omnimapper::registration, whose PCD/PLY
// reader links PCL). The main command module lists them under their own
// names and descriptions (one table, below), and hands the whole command line
// to the tools module when one is chosen, so `omnimapper simulate --help`,
// its options and its errors are the real command's.
#pragma once

#include <CLI/CLI.hpp>

namespace omnimapper::apps {

struct ToolCommand {
  const char* name;
  const char* description;
};

/// The tool commands, in the order `omnimapper --help` lists them.
inline constexpr ToolCommand kToolCommands[] = {
    {"generate-graph", "Write a noisy synthetic 2D pose graph with loop closures"},
    {"perturb-odometry",
     "Rewrite a CARMEN log with drifting odometry (scale error, heading drift per metre, "
     "white noise); the scans and the original log (the reference) are unchanged"},
    {"simulate",
     "Write synthetic sensor data in real dataset formats (CARMEN, KAIST, PCD, TUM RGB-D) with "
     "ground truth"},
    {"register",
     "register SOURCE onto TARGET (PCD, PLY or KITTI .bin) and print T_target_source, fitness, "
     "rmse, iterations, time_ms"},
};

/// The description of tool command `name` (kToolCommands); aborts on an unknown name.
const char* toolCommandDescription(const char* name);

/// In the main module: one subcommand per tool command that takes the rest of
/// the command line unparsed and runs the tools module's entry point with the
/// program's argv (argc, argv), storing its exit code.
void registerToolCommandStubs(CLI::App& app, int argc, char** argv, int* exit_code);

}  // namespace omnimapper::apps
