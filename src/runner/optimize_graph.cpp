// optimizeGraph: the initial guess, the batch and the incremental replay, and
// the report's JSON and text forms.
#include "omnimapper/runner/optimize_graph.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/eval/json_report.h"
#include "omnimapper/eval/statistics.h"
#include "wall_clock.h"

namespace omnimapper::runner {

using core::Result;
using core::Status;

namespace {

using Clock = detail::SteadyClock;
using detail::secondsSince;

// The incremental replay runs on the sliding backend.
core::BackendOptions backendOptionsOf(const OptimizeOptions& o) {
  core::BackendOptions b = o.backend;
  b.mode = o.mode == OptimizeMode::kIncremental ? core::BackendMode::kSliding
                                                : core::BackendMode::kBatch;
  return b;
}

// The one asked for; with auto, the file's guess (completed by the spanning
// tree for edges-only or partial files) or, in batch mode, the chordal
// relaxation when that one has the lower chi2.
Result<core::Values> initialGuess(const core::PoseGraph& graph, const OptimizeOptions& options,
                                  std::size_t vertices) {
  switch (options.init) {
    case InitialGuess::kChordal:
      return core::initializeChordal(graph);
    case InitialGuess::kSpanningTree:
      return core::initializeSpanningTree(graph, true);
    case InitialGuess::kAuto:
    case InitialGuess::kFile:
      break;
  }
  Result<core::Values> file = graph.initial.size() < vertices
                                  ? core::initializeSpanningTree(graph, false)
                                  : Result<core::Values>(graph.initial);
  if (!file.ok() || options.init == InitialGuess::kFile || options.mode != OptimizeMode::kBatch)
    return file;
  // A guess far from the optimum (odometry drift, files in a bad basin) costs
  // many more LM iterations than the relaxation -- two sparse linear solves
  // (Carlone et al., ICRA 2015) -- and from some files LM ends in a local
  // minimum (city10000 under GTSAM's LM). Measured on the REFERENCE.md graphs
  // the chordal guess was always the lower one, by 12x (intel) to 10^6x
  // (city10000). Keep the file's guess when it is at least as good: the
  // relaxation ignores the information matrices' rotation-translation coupling.
  auto chordal = core::initializeChordal(graph);
  if (!chordal.ok()) return file;
  return graph.chi2(*chordal) < graph.chi2(*file) ? std::move(chordal) : std::move(file);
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

// Everything optimizeGraph shares between the two replays.
struct Problem {
  const core::PoseGraph& graph;
  std::vector<std::uint64_t> ids;
  std::vector<core::FactorPtr> factors;  ///< one per edge, in edge order
  core::Values initial;
  std::unique_ptr<core::Backend> backend;
  int max_iterations = 0;  ///< cap of the final batch solve
};

Status addVertex(Problem& p, std::uint64_t id, const core::Variable& value) {
  if (Status s = p.backend->addVariable(core::X(id), value); !s) return s;
  if (p.graph.fixed.count(id)) return p.backend->setConstant(core::X(id), true);
  return Status::Ok();
}

// A graph in several pieces has no relative pose between them: batch mode
// would optimise each piece in its own arbitrary frame, the spanning tree
// cannot reach the others. Both modes refuse it the same way, naming one
// vertex of another piece.
Status checkConnected(const core::PoseGraph& graph, const std::vector<std::uint64_t>& ids) {
  if (ids.size() < 2) return Status::Ok();
  std::map<std::uint64_t, std::uint64_t> parent;
  for (std::uint64_t id : ids) parent[id] = id;
  const auto root = [&parent](std::uint64_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const core::PoseGraphEdge& e : graph.edges) parent[root(e.from)] = root(e.to);
  std::map<std::uint64_t, std::size_t> pieces;  // root -> size
  for (std::uint64_t id : ids) ++pieces[root(id)];
  if (pieces.size() == 1) return Status::Ok();
  const std::uint64_t first = root(ids.front());
  std::uint64_t other = ids.front();
  for (std::uint64_t id : ids) {
    if (root(id) != first) {
      other = id;
      break;
    }
  }
  return Status::Error("the graph is not connected: " + std::to_string(pieces.size()) +
                       " separate pieces (vertex " + std::to_string(other) +
                       " has no path of edges to vertex " + std::to_string(ids.front()) +
                       "); their relative poses are unobservable, so neither batch nor --init "
                       "can place them. Add the missing edges or split the file");
}

// The solver stopped at the iteration cap without converging: a warning in the
// report (text and JSON), not an error -- the estimate may still be usable.
void noteIterationCap(const core::UpdateStats& stats, int cap, OptimizeReport& report) {
  if (stats.converged || stats.iterations < cap) return;
  report.warnings.push_back("the solver hit the iteration cap (" + std::to_string(cap) +
                            ") without converging; raise --max-iterations or try --init chordal");
}

Status replayBatch(Problem& p, OptimizeReport& report) {
  for (std::uint64_t id : p.ids) {
    if (Status s = addVertex(p, id, p.initial.at(core::X(id))); !s) return s;
  }
  for (const auto& f : p.factors) {
    if (auto r = p.backend->addFactor(f); !r.ok()) return r.status();
  }
  report.initial_chi2 = p.backend->chi2();
  const auto t_opt = Clock::now();
  const core::UpdateStats stats = p.backend->optimizeBatch();
  report.iterations = stats.iterations;
  noteIterationCap(stats, p.max_iterations, report);
  report.time_s += secondsSince(t_opt);
  report.final_chi2 = p.backend->chi2();
  return Status::Ok();
}

// The initial value of a new vertex: composed along its odometry edge (id-1
// -> id) if there is one, else along any edge to an earlier vertex, else the
// initial guess.
core::Variable incrementalStart(const Problem& p, std::uint64_t id,
                                const std::vector<std::size_t>& incident) {
  const core::PoseGraphEdge* odo = nullptr;
  for (std::size_t i : incident) {
    const auto& e = p.graph.edges[i];
    const std::uint64_t other = e.from == id ? e.to : e.from;
    if (other == id) continue;
    if (odo == nullptr || other + 1 == id) odo = &e;
  }
  if (odo != nullptr) {
    const std::uint64_t other = odo->from == id ? odo->to : odo->from;
    if (const auto from = p.backend->estimate(core::X(other))) {
      return composeAlong(p.graph, *odo, *from, other);
    }
  }
  return p.initial.at(core::X(id));
}

UpdateLatency latencyOf(const std::vector<double>& ms) {
  UpdateLatency l;
  l.updates = ms.size();
  if (ms.empty()) return l;
  l.median_ms = eval::percentile(ms, 0.5);
  l.p95_ms = eval::percentile(ms, 0.95);
  l.max_ms = *std::max_element(ms.begin(), ms.end());
  return l;
}

Status replayIncremental(Problem& p, OptimizeReport& report) {
  // Edges grouped by their later endpoint, so each vertex arrives with its
  // edges to earlier vertices.
  std::map<std::uint64_t, std::vector<std::size_t>> edges_at;
  for (std::size_t i = 0; i < p.graph.edges.size(); ++i) {
    const auto& e = p.graph.edges[i];
    edges_at[std::max(e.from, e.to)].push_back(i);
  }
  // chi2 of the initial guess, as in batch mode.
  report.initial_chi2 = 0.0;
  for (const auto& f : p.factors) report.initial_chi2 += f->chi2(p.initial);
  std::vector<double> latencies_ms;
  latencies_ms.reserve(p.ids.size());
  const auto t_opt = Clock::now();
  for (std::uint64_t id : p.ids) {
    const auto t_update = Clock::now();
    const std::vector<std::size_t>& incident = edges_at[id];
    if (Status s = addVertex(p, id, incrementalStart(p, id, incident)); !s) return s;
    for (std::size_t i : incident) {
      if (auto r = p.backend->addFactor(p.factors[i]); !r.ok()) return r.status();
    }
    report.iterations += p.backend->update().iterations;
    latencies_ms.push_back(1e3 * secondsSince(t_update));
  }
  report.chi2_after_last_update = p.backend->chi2();
  report.update_latency = latencyOf(latencies_ms);
  const core::UpdateStats stats = p.backend->optimizeBatch();
  report.iterations += stats.iterations;
  noteIterationCap(stats, p.max_iterations, report);
  report.time_s += secondsSince(t_opt);
  report.final_chi2 = p.backend->chi2();
  return Status::Ok();
}

// chi2 in %g-like form once it is large: never the 300 digits %f prints.
std::string chi2Text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), std::abs(v) < 1e9 ? "%.6f" : "%.9g", v);
  return buf;
}

std::string fixed(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

}  // namespace

namespace {
constexpr core::EnumName<OptimizeMode> kOptimizeModeNames[] = {
    {OptimizeMode::kBatch, "batch"}, {OptimizeMode::kIncremental, "incremental"}};
constexpr core::EnumName<InitialGuess> kInitialGuessNames[] = {
    {InitialGuess::kAuto, "auto"},
    {InitialGuess::kSpanningTree, "spanning_tree"},
    {InitialGuess::kChordal, "chordal"},
    {InitialGuess::kFile, "file"},
    {InitialGuess::kFile, "none"}};
}  // namespace

Result<OptimizeMode> parseOptimizeMode(const std::string& name) {
  return core::parseEnum(kOptimizeModeNames, name, "--mode");
}

const char* optimizeModeName(OptimizeMode mode) { return core::enumName(kOptimizeModeNames, mode); }

Result<InitialGuess> parseInitialGuess(const std::string& name) {
  return core::parseEnum(kInitialGuessNames, name, "--init");
}

Status OptimizeOptions::validate() const { return backendOptionsOf(*this).validate(); }

Result<OptimizeReport> optimizeGraph(const core::PoseGraph& graph, const OptimizeOptions& options) {
  const auto t_total = Clock::now();
  if (Status s = options.validate(); !s) return s;
  OptimizeReport report;
  report.mode = options.mode;
  report.dimension = graph.dimension;
  report.edges = graph.edges.size();
  report.repaired_edges = graph.repaired_edges.size();

  Problem p{graph, graph.vertexIds(), {}, {}, nullptr, options.backend.max_iterations};
  report.vertices = p.ids.size();
  if (Status s = checkConnected(graph, p.ids); !s) return s;
  auto factors = graph.toFactors(options.kernel);
  if (!factors.ok()) return factors.status();
  p.factors = std::move(factors).value();
  // The initial guess counts as optimisation time; setting up the backend does not.
  const auto t_init = Clock::now();
  auto initial = initialGuess(graph, options, p.ids.size());
  if (!initial.ok()) return initial.status();
  p.initial = std::move(initial).value();
  report.time_s = secondsSince(t_init);
  auto backend = backend::createCeresBackend(backendOptionsOf(options));
  if (!backend.ok()) return backend.status();
  p.backend = std::move(backend).value();

  const Status replayed =
      options.mode == OptimizeMode::kBatch ? replayBatch(p, report) : replayIncremental(p, report);
  if (!replayed) return replayed;
  report.estimates = p.backend->estimates();
  report.total_time_s = secondsSince(t_total);
  return report;
}

Result<OptimizeReport> optimizeGraphFile(const std::filesystem::path& input,
                                         const io::GraphReadOptions& read_options,
                                         const OptimizeOptions& options,
                                         const std::filesystem::path& output) {
  const auto t_total = Clock::now();
  auto graph = io::readGraphFile(input, read_options);
  if (!graph.ok()) return graph.status();
  auto report = optimizeGraph(*graph, options);
  if (!report.ok()) return report;
  report->input = input.string();
  if (!output.empty()) {
    if (Status s = io::writeG2o(output, *graph, &report->estimates); !s) return s;
    report->output = output.string();
  }
  report->total_time_s = secondsSince(t_total);
  return report;
}

Result<std::string> toJson(const OptimizeReport& r) {
  eval::JsonDocument o = eval::JsonDocument::object();
  o["input"] = r.input;
  o["mode"] = optimizeModeName(r.mode);
  o["vertices"] = r.vertices;
  o["edges"] = r.edges;
  o["initial_chi2"] = r.initial_chi2;
  o["final_chi2"] = r.final_chi2;
  o["iterations"] = r.iterations;
  o["time_s"] = r.time_s;
  o["total_time_s"] = r.total_time_s;
  o["warnings"] = r.warnings;
  if (r.update_latency && r.update_latency->updates > 0) {
    o["update_latency_ms"] = {{"median", r.update_latency->median_ms},
                              {"p95", r.update_latency->p95_ms},
                              {"max", r.update_latency->max_ms}};
    o["chi2_after_last_update"] = r.chi2_after_last_update.value_or(r.final_chi2);
    o["chi2_after_final_batch"] = r.final_chi2;
  }
  return eval::dumpJsonReport(o);
}

std::string formatReport(const OptimizeReport& r) {
  std::ostringstream out;
  out << "graph           " << r.input << " (" << r.dimension << "D)\n";
  out << "|V| = " << r.vertices << ", |E| = " << r.edges << "\n";
  out << "initial chi2    " << chi2Text(r.initial_chi2) << "\n";
  out << "final chi2      " << chi2Text(r.final_chi2) << "\n";
  out << "iterations      " << r.iterations << "\n";
  out << "time            " << fixed("%.3f", r.time_s) << " s optimise, "
      << fixed("%.3f", r.total_time_s) << " s total\n";
  if (r.update_latency && r.update_latency->updates > 0) {
    const UpdateLatency& l = *r.update_latency;
    out << "update latency  median " << fixed("%.3f", l.median_ms) << " ms, p95 "
        << fixed("%.3f", l.p95_ms) << " ms, max " << fixed("%.3f", l.max_ms) << " ms ("
        << l.updates << " updates)\n";
    out << "chi2 after last update " << chi2Text(r.chi2_after_last_update.value_or(0.0))
        << ", after final batch " << chi2Text(r.final_chi2) << "\n";
  }
  if (r.repaired_edges > 0) {
    out << "repaired        " << r.repaired_edges
        << " edges with non-positive-definite information\n";
  }
  for (const std::string& w : r.warnings) out << "warning         " << w << "\n";
  if (!r.output.empty()) out << "written         " << r.output << "\n";
  return out.str();
}

}  // namespace omnimapper::runner
