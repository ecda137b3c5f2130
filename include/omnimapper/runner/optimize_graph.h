// optimizeGraph: optimise a pose graph (g2o / TORO, core::PoseGraph) in batch
// or incrementally, vertex by vertex through the sliding backend -- the work
// behind `omnimapper optimize`, callable from any program.
//
//   initial guess   the graph's own (completed along a spanning tree when it
//                   is partial) or, batch only, the chordal relaxation when
//                   that has the lower chi2 (auto); or a spanning tree /
//                   chordal relaxation as asked
//   batch           every vertex and edge, then one Backend::optimizeBatch()
//   incremental     vertices in id order, each with its edges to earlier
//                   vertices and initialised by composing its odometry edge
//                   (id-1 -> id, else any edge to an earlier vertex) onto the
//                   current estimate; Backend::update() after each, timed;
//                   then one final optimizeBatch()
//
// chi2 is g2o's: the sum over every edge of |R e|^2 at the estimate, without
// the robust kernel (core::Backend::chi2). Times are wall-clock seconds of
// std::chrono::steady_clock. Vertex n is the key core::X(n).
//
// Errors (Status): invalid options, a graph that is not connected (in both
// modes and with every --init: the relative pose of two pieces is not
// observable), a graph the backend rejects (no vertices, an edge to an
// unknown vertex), unreadable or unwritable files. Hitting the iteration cap
// without converging is a warning in OptimizeReport::warnings. The report serialises to
// one JSON object (toJson; a non-finite number, e.g. a diverged chi2, is an
// error naming the key) or to the CLI's text table (formatReport).
//
// Threads: runs on the caller's thread (Ceres may use options.backend.num_threads).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/graph/values.h"
#include "omnimapper/io/graph_file.h"

namespace omnimapper::runner {

enum class OptimizeMode {
  kBatch,        ///< one batch solve over the whole graph
  kIncremental,  ///< vertex by vertex (core::BackendMode::kSliding), then a final batch
};

enum class InitialGuess {
  /// The graph's guess (a spanning tree fills the vertices it lacks); in
  /// batch mode the chordal relaxation instead when its chi2 is lower.
  kAuto,
  /// The graph's guess, a spanning tree filling the vertices it lacks; never
  /// the relaxation.
  kFile,
  kSpanningTree,  ///< composed along a spanning tree, replacing the graph's guess
  kChordal,       ///< chordal rotation relaxation, then linear translations
};

/// "batch" or "incremental".
core::Result<OptimizeMode> parseOptimizeMode(const std::string& name);
const char* optimizeModeName(OptimizeMode mode);
/// "auto", "file" (also "none": the file's guess), "spanning_tree" or "chordal".
core::Result<InitialGuess> parseInitialGuess(const std::string& name);

/// Relative cost decrease per iteration below which a pose-graph solve stops
/// (OptimizeOptions' backend.function_tolerance): the idea of GTSAM's
/// relativeErrorTol. The backend's own default, 1e-9, converges to the last
/// digits: parking-garage then takes 19 iterations instead of 3-4 for a chi2
/// 0.02 % lower. Measured on the REFERENCE.md graphs, 1e-4 stays within
/// 1.0003x of the best chi2 (docs/benchmarks.md).
inline constexpr double kOptimizeFunctionTolerance = 1e-4;

struct OptimizeOptions {
  OptimizeOptions() { backend.function_tolerance = kOptimizeFunctionTolerance; }

  OptimizeMode mode = OptimizeMode::kBatch;
  InitialGuess init = InitialGuess::kAuto;
  core::RobustKernel kernel;  ///< on every edge; default none
  /// Solver, iteration caps, tolerances, window and re-linearisation settings
  /// (ranges in core/graph/backend.h), with function_tolerance set to
  /// kOptimizeFunctionTolerance. Its `mode` is ignored: `mode` above decides.
  core::BackendOptions backend;
  /// OK, or what is out of range.
  core::Status validate() const;
};

/// Wall-clock latency of the incremental updates, milliseconds (percentiles
/// interpolate linearly between order statistics, eval::percentile).
struct UpdateLatency {
  std::size_t updates = 0;
  double median_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

struct OptimizeReport {
  std::string input;   ///< the graph file (optimizeGraphFile); empty for optimizeGraph
  std::string output;  ///< the written g2o file; empty when none was written
  OptimizeMode mode = OptimizeMode::kBatch;
  int dimension = 2;  ///< 2 (SE(2)) or 3 (SE(3))
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t repaired_edges = 0;  ///< information matrices repaired at load time
  double initial_chi2 = 0.0;       ///< at the initial guess
  double final_chi2 = 0.0;         ///< after the (final) batch solve
  int iterations = 0;              ///< solver iterations, all updates and batches
  double time_s = 0.0;             ///< initial guess plus optimisation
  /// optimizeGraph: the whole call; optimizeGraphFile: reading and writing included.
  double total_time_s = 0.0;
  /// Incremental mode only: the updates' latency and the chi2 before the final batch.
  std::optional<UpdateLatency> update_latency;
  std::optional<double> chi2_after_last_update;
  core::Values estimates;  ///< the optimised pose of every vertex
  /// Things the user should know that did not stop the run, e.g. the final
  /// batch hit the iteration cap without converging.
  std::vector<std::string> warnings;
};

/// Optimises `graph` as `options` say.
core::Result<OptimizeReport> optimizeGraph(const core::PoseGraph& graph,
                                           const OptimizeOptions& options);

/// Reads `input` (io::readGraphFile), optimises it, and writes the result as
/// g2o to `output` unless it is empty.
core::Result<OptimizeReport> optimizeGraphFile(const std::filesystem::path& input,
                                               const io::GraphReadOptions& read_options,
                                               const OptimizeOptions& options,
                                               const std::filesystem::path& output = {});

/// One line of JSON: {"input", "mode", "vertices", "edges", "initial_chi2",
/// "final_chi2", "iterations", "time_s", "total_time_s", "warnings" (a list of
/// strings, empty when there is nothing to say)} and, incremental only,
/// "update_latency_ms": {"median", "p95", "max"}, "chi2_after_last_update",
/// "chi2_after_final_batch". An error naming the key when a number is not finite.
core::Result<std::string> toJson(const OptimizeReport& report);

/// The text table of `omnimapper optimize` (graph, sizes, chi2, iterations,
/// times, latency, repairs, written file), one item per line.
std::string formatReport(const OptimizeReport& report);

}  // namespace omnimapper::runner
