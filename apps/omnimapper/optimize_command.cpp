// `omnimapper optimize`: load a g2o/TORO pose graph, optimise it in batch or
// incrementally (runner::optimizeGraphFile), print the report as text or one
// JSON object, and write the result.
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "omnimapper/runner/optimize_graph.h"

namespace omnimapper::apps {

namespace {

// The names the command parses; the numbers bind to `options` directly.
struct OptimizeArgs {
  std::string input;
  std::string output;
  std::string mode = "batch";
  std::string robust = "none";
  std::string init = "auto";
  std::string solver = "lm";
  bool repair_information = false;
  io::GraphReadOptions read;  ///< the absurd-value bounds bind here
  bool json = false;
  runner::OptimizeOptions options;  ///< BackendOptions defaults: 100 iterations, window 20, ...
};

runner::OptimizeOptions optionsOf(const OptimizeArgs& a) {
  runner::OptimizeOptions o = a.options;
  o.mode = orThrow(runner::parseOptimizeMode(a.mode));
  o.init = orThrow(runner::parseInitialGuess(a.init));
  o.kernel = orThrow(core::RobustKernel::parse(a.robust));
  o.backend.solver = orThrow(core::parseSolverType(a.solver));
  return o;
}

int runOptimize(const OptimizeArgs& a) {
  io::GraphReadOptions read_options = a.read;
  if (a.repair_information) read_options.information_policy = io::InformationPolicy::kRepair;
  const runner::OptimizeReport report =
      orThrow(runner::optimizeGraphFile(a.input, read_options, optionsOf(a), a.output));
  std::cout << (a.json ? orThrow(runner::toJson(report)) + "\n" : runner::formatReport(report));
  return 0;
}

}  // namespace

void registerOptimizeCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<OptimizeArgs>();
  core::BackendOptions& b = args->options.backend;
  CLI::App* cmd = app.add_subcommand("optimize", "Optimise a g2o/TORO pose graph");
  cmd->add_option("input", args->input, "g2o or TORO graph file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "write the optimised graph (g2o)");
  cmd->add_option("--mode", args->mode,
                  "batch, or incremental (vertex by vertex, sliding re-linearisation)")
      ->check(CLI::IsMember({"batch", "incremental"}));
  cmd->add_option("--robust", args->robust,
                  "robust kernel on every edge: none, huber:S, cauchy:S, geman_mcclure:S");
  cmd->add_option("--init", args->init,
                  "initial guess: auto (the file's, else a spanning tree; in batch mode the "
                  "chordal relaxation when its chi2 is lower), file (never the relaxation), "
                  "spanning_tree, chordal")
      ->check(CLI::IsMember({"auto", "file", "none", "spanning_tree", "chordal"}));
  cmd->add_option("--solver", args->solver, "lm or dogleg")
      ->check(CLI::IsMember({"lm", "levenberg_marquardt", "dogleg"}));
  cmd->add_option("--max-iterations", b.max_iterations, "iteration cap of the batch solve")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--window", b.window_size, "incremental: poses always active")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--batch-every", b.batch_every,
                  "incremental: full batch every K updates (0 = never)")
      ->check(CLI::Range(0, 1000000000));
  cmd->add_option("--relinearize-threshold", b.relinearize_threshold,
                  "incremental: a variable moving more than this wakes its neighbours")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--loop-span-chi2", b.loop_span_chi2_per_dim,
                  "incremental: a loop closure with chi2 above this times its dimension activates "
                  "the poses along the loop")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--auto-batch", b.auto_batch_tolerance,
                  "incremental: batch when the cost per factor exceeds the last batch's by this "
                  "fraction (0 = off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--function-tolerance", b.function_tolerance,
                  "stop when the relative cost decrease of an iteration falls below this")
      ->check(CLI::Range(1e-300, 0.999));
  cmd->add_option("--threads", b.num_threads, "solver threads")->check(CLI::Range(1, 64));
  cmd->add_flag("--repair-information", args->repair_information,
                "repair non-positive-definite information matrices instead of failing");
  cmd->add_option("--max-abs-pose", args->read.max_abs_pose,
                  "largest magnitude of a vertex or edge pose number (m, rad); larger is an "
                  "error naming file:line")
      ->check(finiteIn(0.0, 1e300))
      ->capture_default_str();
  cmd->add_option("--max-abs-information", args->read.max_abs_information,
                  "largest magnitude of an information entry; larger is an error naming file:line")
      ->check(finiteIn(0.0, 1e300))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object");
  setGuardedCallback(cmd, exit_code, [args] { return runOptimize(*args); });
}

}  // namespace omnimapper::apps
