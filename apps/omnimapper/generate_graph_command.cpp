// `omnimapper generate-graph`: a noisy synthetic 2D pose graph with loop
// closures (sim::generateManhattanGraph, a Manhattan-world random walk in the
// style of Olson's M3500), so the default demo needs no downloaded data.
// Ground truth is written beside it.
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "tool_commands.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/sim/manhattan_graph.h"

namespace omnimapper::apps {

namespace {

struct GenerateArgs {
  std::string output;
  unsigned seed = 42;
  sim::ManhattanGraphOptions options;
};

int runGenerate(const GenerateArgs& a) {
  sim::ManhattanGraphOptions o = a.options;
  o.seed = a.seed;
  const sim::ManhattanGraph g = orThrow(sim::generateManhattanGraph(o));
  orThrow(io::writeG2o(a.output, g.graph));
  const std::string gt_path = a.output + ".groundtruth.g2o";
  orThrow(io::writeG2o(gt_path, g.ground_truth));
  std::cout << "wrote " << a.output << " (" << o.poses << " poses, " << g.graph.edges.size()
            << " edges, " << g.loop_closures << " loop closures, seed " << a.seed
            << ") and ground truth " << gt_path << "\n";
  return 0;
}

}  // namespace

void registerGenerateGraphCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<GenerateArgs>();
  sim::ManhattanGraphOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand("generate-graph", toolCommandDescription("generate-graph"));
  cmd->add_option("-o,--output", args->output, "output g2o file")->required();
  cmd->add_option("--poses", o.poses, "number of poses")
      ->check(CLI::Range(2, sim::ManhattanGraphOptions::kMaxPoses));
  cmd->add_option("--seed", args->seed, "random seed");
  cmd->add_option("--sigma-xy", o.sigma_xy, "odometry noise per step, metres")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sigma-theta", o.sigma_theta, "odometry noise per step, radians")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--loop-radius", o.loop_radius, "loop closure radius, metres")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--min-loop-gap", o.min_loop_gap, "minimum steps between loop ends")
      ->check(CLI::Range(1, 1000000));
  setGuardedCallback(cmd, exit_code, [args] { return runGenerate(*args); });
}

}  // namespace omnimapper::apps
