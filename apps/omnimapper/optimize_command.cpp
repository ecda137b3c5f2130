// `omnimapper optimize`: load a g2o/TORO pose graph, optimise it in batch or
// incrementally (vertex by vertex through sliding re-linearisation), report
// chi2 and timing, and write the result.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/io/graph_file.h"

namespace omnimapper::apps {

namespace {

using Clock = std::chrono::steady_clock;

struct OptimizeArgs {
  std::string input;
  std::string output;
  std::string mode = "batch";
  std::string robust = "none";
  std::string init = "auto";
  std::string solver = "lm";
  int max_iterations = 100;
  int window = 20;
  int batch_every = 0;
  int threads = 1;
  double relinearize_threshold = 0.0005;
  double loop_span_chi2 = 3.0;
  double auto_batch = 0.0;
  double function_tolerance = 1e-9;
  bool repair_information = false;
  bool json = false;
};

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

template <typename T>
T orThrow(core::Result<T> r) {
  if (!r.ok()) throw std::runtime_error(r.error());
  return std::move(r).value();
}
void orThrow(const core::Status& s) {
  if (!s.ok()) throw std::runtime_error(s.message());
}

// The pose of vertex `to` from the estimate of `from` and edge `e`, in either direction.
core::Variable composeAlong(const core::PoseGraph& g, const core::PoseGraphEdge& e,
                            const core::Variable& from_value, std::uint64_t from) {
  if (g.dimension == 2) {
    const core::Pose2 p = from_value.pose2();
    return core::Variable::fromPose2(e.from == from ? p * e.z2 : p * e.z2.inverse());
  }
  const core::Pose3 p = from_value.pose3();
  return core::Variable::fromPose3(e.from == from ? p * e.z3 : p * e.z3.inverse());
}

int runOptimize(const OptimizeArgs& a) {
  const auto t_total = Clock::now();
  io::GraphReadOptions read_options;
  if (a.repair_information) read_options.information_policy = io::InformationPolicy::kRepair;
  core::PoseGraph graph = orThrow(io::readGraphFile(a.input, read_options));
  const core::RobustKernel kernel = orThrow(core::RobustKernel::parse(a.robust));
  std::vector<core::FactorPtr> factors = orThrow(graph.toFactors(kernel));
  const std::vector<std::uint64_t> ids = graph.vertexIds();

  // Initial guess: the file's (completed by the spanning tree for edges-only
  // or partial files), or the one asked for.
  const bool incomplete = graph.initial.size() < ids.size();
  core::Values initial;
  const auto t_init = Clock::now();
  if (a.init == "chordal") {
    initial = orThrow(core::initializeChordal(graph));
  } else if (a.init == "spanning_tree") {
    initial = orThrow(core::initializeSpanningTree(graph, true));
  } else if (a.init == "auto" || a.init == "none") {
    initial = incomplete ? orThrow(core::initializeSpanningTree(graph, false)) : graph.initial;
  } else {
    throw std::runtime_error("--init: expected auto, spanning_tree or chordal, got '" + a.init + "'");
  }
  const double init_time = since(t_init);

  core::BackendOptions options;
  options.mode = a.mode == "incremental" ? core::BackendMode::kSliding : core::BackendMode::kBatch;
  if (a.mode != "batch" && a.mode != "incremental") {
    throw std::runtime_error("--mode: expected batch or incremental, got '" + a.mode + "'");
  }
  options.solver = orThrow(core::parseSolverType(a.solver));
  options.max_iterations = a.max_iterations;
  options.window_size = a.window;
  options.batch_every = a.batch_every;
  options.num_threads = a.threads;
  options.relinearize_threshold = a.relinearize_threshold;
  options.loop_span_chi2_per_dim = a.loop_span_chi2;
  options.auto_batch_tolerance = a.auto_batch;
  options.function_tolerance = a.function_tolerance;
  std::unique_ptr<core::Backend> backend = orThrow(backend::createCeresBackend(options));

  std::ostringstream out;
  std::vector<double> latencies_ms;
  double chi2_initial = 0.0, chi2_final = 0.0, chi2_last_update = 0.0, opt_time = 0.0;
  int iterations = 0;

  if (options.mode == core::BackendMode::kBatch) {
    for (std::uint64_t id : ids) orThrow(backend->addVariable(core::X(id), initial.at(core::X(id))));
    for (std::uint64_t id : graph.fixed) orThrow(backend->setConstant(core::X(id), true));
    for (const auto& f : factors) orThrow(backend->addFactor(f).status());
    chi2_initial = backend->chi2();
    const auto t_opt = Clock::now();
    const core::UpdateStats stats = backend->optimizeBatch();
    opt_time = since(t_opt) + init_time;
    iterations = stats.iterations;
    chi2_final = backend->chi2();
  } else {
    // Edges grouped by their later endpoint, so each vertex arrives with its
    // edges to earlier vertices.
    std::map<std::uint64_t, std::vector<std::size_t>> edges_at;
    for (std::size_t i = 0; i < graph.edges.size(); ++i) {
      const auto& e = graph.edges[i];
      edges_at[std::max(e.from, e.to)].push_back(i);
    }
    // chi2 of the initial guess, as in batch mode (not part of the timing).
    {
      chi2_initial = 0.0;
      for (const auto& f : factors) chi2_initial += f->chi2(initial);
    }
    const auto t_opt = Clock::now();
    for (std::uint64_t id : ids) {
      const auto t_update = Clock::now();
      const auto& incident = edges_at[id];
      // Initialise from the odometry edge (id-1 -> id) if there is one, else any
      // edge to an earlier vertex, else the chosen initial guess.
      const core::PoseGraphEdge* odo = nullptr;
      for (std::size_t i : incident) {
        const auto& e = graph.edges[i];
        const std::uint64_t other = e.from == id ? e.to : e.from;
        if (other == id) continue;
        if (odo == nullptr || other + 1 == id) odo = &e;
      }
      core::Variable value = initial.at(core::X(id));
      if (odo != nullptr) {
        const std::uint64_t other = odo->from == id ? odo->to : odo->from;
        value = composeAlong(graph, *odo, *backend->estimate(core::X(other)), other);
      }
      orThrow(backend->addVariable(core::X(id), value));
      if (graph.fixed.count(id)) orThrow(backend->setConstant(core::X(id), true));
      for (std::size_t i : incident) orThrow(backend->addFactor(factors[i]).status());
      const core::UpdateStats stats = backend->update();
      iterations += stats.iterations;
      latencies_ms.push_back(1e3 * since(t_update));
    }
    chi2_last_update = backend->chi2();
    const core::UpdateStats stats = backend->optimizeBatch();
    iterations += stats.iterations;
    opt_time = since(t_opt) + init_time;
    chi2_final = backend->chi2();
  }

  if (!a.output.empty()) {
    const core::Values result = backend->estimates();
    orThrow(io::writeG2o(a.output, graph, &result));
  }
  const double total_time = since(t_total);

  char buf[512];
  if (a.json) {
    out << "{\"input\": \"" << a.input << "\", \"mode\": \"" << a.mode << "\", ";
    std::snprintf(buf, sizeof(buf),
                  "\"vertices\": %zu, \"edges\": %zu, \"initial_chi2\": %.10g, \"final_chi2\": %.10g, "
                  "\"iterations\": %d, \"time_s\": %.6f, \"total_time_s\": %.6f",
                  ids.size(), graph.edges.size(), chi2_initial, chi2_final, iterations, opt_time, total_time);
    out << buf;
    if (!latencies_ms.empty()) {
      std::snprintf(buf, sizeof(buf),
                    ", \"update_latency_ms\": {\"median\": %.6f, \"p95\": %.6f, \"max\": %.6f}, "
                    "\"chi2_after_last_update\": %.10g, \"chi2_after_final_batch\": %.10g",
                    percentile(latencies_ms, 0.5), percentile(latencies_ms, 0.95),
                    *std::max_element(latencies_ms.begin(), latencies_ms.end()), chi2_last_update, chi2_final);
      out << buf;
    }
    out << "}\n";
  } else {
    out << "graph           " << a.input << " (" << graph.dimension << "D)\n";
    std::snprintf(buf, sizeof(buf), "|V| = %zu, |E| = %zu\n", ids.size(), graph.edges.size());
    out << buf;
    std::snprintf(buf, sizeof(buf), "initial chi2    %.6f\nfinal chi2      %.6f\niterations      %d\n",
                  chi2_initial, chi2_final, iterations);
    out << buf;
    std::snprintf(buf, sizeof(buf), "time            %.3f s optimise, %.3f s total\n", opt_time, total_time);
    out << buf;
    if (!latencies_ms.empty()) {
      std::snprintf(buf, sizeof(buf),
                    "update latency  median %.3f ms, p95 %.3f ms, max %.3f ms (%zu updates)\n"
                    "chi2 after last update %.6f, after final batch %.6f\n",
                    percentile(latencies_ms, 0.5), percentile(latencies_ms, 0.95),
                    *std::max_element(latencies_ms.begin(), latencies_ms.end()), latencies_ms.size(),
                    chi2_last_update, chi2_final);
      out << buf;
    }
    if (!graph.repaired_edges.empty()) {
      out << "repaired        " << graph.repaired_edges.size()
          << " edges with non-positive-definite information\n";
    }
    if (!a.output.empty()) out << "written         " << a.output << "\n";
  }
  std::cout << out.str();
  return 0;
}

}  // namespace

void registerOptimizeCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<OptimizeArgs>();
  CLI::App* cmd = app.add_subcommand("optimize", "Optimise a g2o/TORO pose graph");
  cmd->add_option("input", args->input, "g2o or TORO graph file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "write the optimised graph (g2o)");
  cmd->add_option("--mode", args->mode, "batch, or incremental (vertex by vertex, sliding re-linearisation)")
      ->check(CLI::IsMember({"batch", "incremental"}));
  cmd->add_option("--robust", args->robust, "robust kernel on every edge: none, huber:S, cauchy:S, geman_mcclure:S");
  cmd->add_option("--init", args->init, "initial guess: auto (file, else spanning tree), spanning_tree, chordal")
      ->check(CLI::IsMember({"auto", "none", "spanning_tree", "chordal"}));
  cmd->add_option("--solver", args->solver, "lm or dogleg")->check(CLI::IsMember({"lm", "levenberg_marquardt", "dogleg"}));
  cmd->add_option("--max-iterations", args->max_iterations, "iteration cap of the batch solve")->check(CLI::Range(1, 10000));
  cmd->add_option("--window", args->window, "incremental: poses always active")->check(CLI::Range(1, 1000000));
  cmd->add_option("--batch-every", args->batch_every, "incremental: full batch every K updates (0 = never)")
      ->check(CLI::Range(0, 1000000000));
  cmd->add_option("--relinearize-threshold", args->relinearize_threshold,
                  "incremental: a variable moving more than this wakes its neighbours")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--loop-span-chi2", args->loop_span_chi2,
                  "incremental: a loop closure with chi2 above this times its dimension activates the poses along the loop")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--auto-batch", args->auto_batch,
                  "incremental: batch when the cost per factor exceeds the last batch's by this fraction (0 = off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--function-tolerance", args->function_tolerance,
                  "stop when the relative cost decrease of an iteration falls below this")
      ->check(CLI::Range(1e-300, 0.999));
  cmd->add_option("--threads", args->threads, "solver threads")->check(CLI::Range(1, 64));
  cmd->add_flag("--repair-information", args->repair_information,
                "repair non-positive-definite information matrices instead of failing");
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args, exit_code]() {
    try {
      *exit_code = runOptimize(*args);
    } catch (const std::exception& e) {
      std::cerr << "omnimapper optimize: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace omnimapper::apps
