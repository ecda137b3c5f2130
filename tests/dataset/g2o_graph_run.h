// Runs a pose-graph file two ways for the g2o_graph tests: `omnimapper run`
// in-process (runner::runMapping over the g2o_graph pseudo-dataset, only the
// graph plugins, batch backend) and `omnimapper optimize`'s batch path
// (runner::optimizeGraphFile). Tests including this link omnimapper::runner,
// omnimapper::plugins and omnimapper::io.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "omnimapper/io/config.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/optimize_graph.h"
#include "omnimapper/runner/run_mapping.h"

namespace omnimapper::testing {

/// A config that feeds `graph` (vertex i at stamp i * period_s seconds) to the
/// graph_odometry ("chain") and graph_edges ("edges") plugins only: constant
/// anchor, no optimisation per commit, one batch solve at the end; outputs in `out`.
inline std::string backendOnlyConfig(const std::filesystem::path& graph, int dimension,
                                     const std::filesystem::path& out, double period_s) {
  return "dataset:\n  type: g2o_graph\n  path: " + graph.string() +
         "\n  params: {period: " + std::to_string(period_s) +
         "}\n"
         "plugins:\n"
         "  - {type: graph_odometry, name: chain, sensors: [graph]}\n"
         "  - {type: graph_edges, name: edges, sensors: [graph]}\n"
         "mapper:\n  dimension: " +
         std::to_string(dimension) +
         "\n  anchor: {mode: constant}\n  optimize_on_commit: false\n"
         "backend: {mode: batch}\nclock: {as_fast_as_possible: true}\n"
         "output: {dir: " +
         out.string() + "}\nlogging: {level: warn}\n";
}

/// runner::runMapping on the config text (named `name` in errors) with the
/// built-in plugins; fails the test when the run errs or ends with a bad status.
inline core::Result<runner::RunSummary> runConfig(const std::string& text,
                                                  const std::string& name) {
  auto config = io::parseConfig(text, name);
  EXPECT_TRUE(config.ok()) << config.error();
  if (!config.ok()) return config.status();
  core::PluginRegistry registry;
  EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  auto summary = runner::runMapping(*config, registry);
  EXPECT_TRUE(summary.ok()) << summary.error();
  if (summary.ok()) {
    EXPECT_TRUE(summary->status.ok()) << summary->status.message();
  }
  return summary;
}

/// What `omnimapper optimize` reports in batch mode for `file` (the file's
/// vertices as the initial values, FIX vertices constant, one factor per edge,
/// one batch solve); fails the test when it errs.
/// `optimize` in batch mode, converged to the backend's own tolerance (the
/// command's looser default stop, 1e-4, would make "the same optimum" a
/// comparison of stopping points) from the file's guess, as `run` starts.
inline core::Result<runner::OptimizeReport> optimizeBatch(const std::filesystem::path& file) {
  runner::OptimizeOptions options;
  options.init = runner::InitialGuess::kFile;
  options.backend.function_tolerance = core::BackendOptions().function_tolerance;
  auto report = runner::optimizeGraphFile(file, io::GraphReadOptions(), options);
  EXPECT_TRUE(report.ok()) << report.error();
  return report;
}

}  // namespace omnimapper::testing
