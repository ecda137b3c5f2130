// Dataset tests of the Ceres backend in batch mode on the public pose graphs of
// ../shared/data/posegraph, through the library only (io::readGraphFile,
// PoseGraph::toFactors, core::initializeChordal / initializeSpanningTree,
// Backend::optimizeBatch). Skipped when the data folder is missing.
//
// Graphs with an initial guess must reach a final chi2 no higher than 1.005 x the "best
// final chi2" of REFERENCE.md's first table; the edges-only graphs must load, be initialised
// by the spanning tree and converge.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/pose_graph.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/runner/optimize_graph.h"
#include "test_data.h"

namespace omnimapper::backend {
namespace {

enum class Init { kFile, kChordal };

struct ReferenceGraph {
  const char* file;
  double best_chi2;  ///< REFERENCE.md, first table, "best final chi2 (solver)"
  Init init;         ///< the initialisation this graph needs (see the comment below)
};

// Reference numbers: ../shared/data/posegraph/REFERENCE.md, first table ("best final chi2",
// g2o's CLI or, for torus3D, a plain Ceres LM run). The initialisation column is what was
// found by running (default BackendOptions, 2026-12-12): the file's guess where batch LM
// from it reaches the reference, chordal relaxation (core::initializeChordal, the CLI's
// `--init chordal`) otherwise. From the file's guess M3500a stops at 6937.7, MIT at 770.7 and
// INTEL_carlone at 21580 (all above the reference); M3500b (12842.8), torus3D (19972.2) and
// sphere_bignoise_vertex3 (743862.7) pass but hit the 100-iteration cap or take 15-33 s,
// while from chordal they reach a lower basin (2054.7, 14574.7, 743862.7) in 1-4 s.
const ReferenceGraph kReferenceGraphs[] = {
    {"intel.g2o", 45.0047, Init::kFile},
    {"M3500.g2o", 137.913, Init::kFile},
    {"M3500a.g2o", 4318.73, Init::kChordal},
    {"M3500b.g2o", 14883.8, Init::kChordal},
    {"MIT.g2o", 526.334, Init::kChordal},
    {"INTEL_carlone.g2o", 215.83, Init::kChordal},
    {"city10000.g2o", 511.985, Init::kFile},
    {"parking-garage.g2o", 1.23868, Init::kFile},
    {"smallGrid3D.g2o", 458.154, Init::kFile},
    {"tinyGrid3D.g2o", 6.72788, Init::kFile},
    {"sphere2500.g2o", 727.149, Init::kFile},
    {"sphere_bignoise_vertex3.g2o", 785283, Init::kChordal},
    {"torus3D.g2o", 19972.4, Init::kChordal},
};

const char* const kEdgesOnlyGraphs[] = {"manhattan.g2o", "CSAIL.g2o", "kitti_00.g2o", "kitti_05.g2o"};

std::filesystem::path posegraphDir() { return testing::dataPath("posegraph"); }

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct BatchRun {
  double initial_chi2 = 0.0;
  double final_chi2 = 0.0;
  core::UpdateStats stats;
};

// Loads `graph` into a batch-mode backend at `initial` (FIX'ed vertices held constant) and
// optimises it.
void runBatch(const core::PoseGraph& graph, const core::Values& initial, BatchRun* run) {
  auto factors = graph.toFactors();
  ASSERT_TRUE(factors.ok()) << factors.error();
  auto backend = createCeresBackend(core::BackendOptions());
  ASSERT_TRUE(backend.ok()) << backend.error();
  core::Backend& b = **backend;
  for (std::uint64_t id : graph.vertexIds()) {
    const core::Variable* v = initial.find(core::X(id));
    ASSERT_NE(v, nullptr) << "no initial value for vertex " << id;
    const core::Status s = b.addVariable(core::X(id), *v);
    ASSERT_TRUE(s.ok()) << s.message();
  }
  for (std::uint64_t id : graph.fixed) ASSERT_TRUE(b.setConstant(core::X(id), true).ok());
  for (const auto& f : *factors) {
    auto id = b.addFactor(f);
    ASSERT_TRUE(id.ok()) << id.error();
  }
  run->initial_chi2 = b.chi2();
  run->stats = b.optimizeBatch();
  run->final_chi2 = b.chi2();
}

class ReferenceDataset : public ::testing::TestWithParam<ReferenceGraph> {};

TEST_P(ReferenceDataset, BatchReachesTheReferenceChi2) {
  if (!std::filesystem::is_directory(posegraphDir())) {
    GTEST_SKIP() << "no dataset folder at " << posegraphDir().string();
  }
  const ReferenceGraph& ref = GetParam();
  const auto t0 = std::chrono::steady_clock::now();
  auto graph = io::readGraphFile(posegraphDir() / ref.file);
  ASSERT_TRUE(graph.ok()) << graph.error();
  ASSERT_EQ(graph->initial.size(), graph->vertexIds().size()) << ref.file << " should have a full guess";
  core::Values initial = graph->initial;
  if (ref.init == Init::kChordal) {
    auto chordal = core::initializeChordal(*graph);
    ASSERT_TRUE(chordal.ok()) << chordal.error();
    initial = std::move(*chordal);
  }
  BatchRun run;
  runBatch(*graph, initial, &run);
  if (HasFatalFailure()) return;
  const double seconds = secondsSince(t0);

  EXPECT_LE(run.final_chi2, 1.005 * ref.best_chi2)
      << ref.file << ": " << run.stats.iterations << " iterations, " << run.stats.message;
  EXPECT_LT(run.final_chi2, run.initial_chi2);
  RecordProperty("init", ref.init == Init::kChordal ? "chordal" : "file");
  RecordProperty("initial_chi2", std::to_string(run.initial_chi2));
  RecordProperty("final_chi2", std::to_string(run.final_chi2));
  RecordProperty("reference_chi2", std::to_string(ref.best_chi2));
  RecordProperty("iterations", run.stats.iterations);
  RecordProperty("seconds", std::to_string(seconds));
  std::printf("%s (%s): chi2 %.10g -> %.10g (reference %.6g, ratio %.6f), %d iterations, %.2f s\n", ref.file,
              ref.init == Init::kChordal ? "chordal" : "file", run.initial_chi2, run.final_chi2, ref.best_chi2,
              run.final_chi2 / ref.best_chi2, run.stats.iterations, seconds);
}

// `omnimapper optimize` with no flags (runner::OptimizeOptions defaults: auto
// initial guess, which takes the chordal relaxation when its chi2 is lower,
// and the optimize command's relative-decrease stop) must need no per-graph
// choice: every graph reaches the reference (issue 15).
TEST_P(ReferenceDataset, OptimizeWithDefaultsReachesTheReferenceChi2) {
  if (!std::filesystem::is_directory(posegraphDir())) {
    GTEST_SKIP() << "no dataset folder at " << posegraphDir().string();
  }
  const ReferenceGraph& ref = GetParam();
  auto report = runner::optimizeGraphFile(posegraphDir() / ref.file, {}, runner::OptimizeOptions());
  ASSERT_TRUE(report.ok()) << report.error();
  EXPECT_LE(report->final_chi2, 1.005 * ref.best_chi2)
      << ref.file << ": " << report->iterations << " iterations";
  EXPECT_TRUE(report->warnings.empty()) << report->warnings.front();
  RecordProperty("final_chi2", std::to_string(report->final_chi2));
  RecordProperty("iterations", report->iterations);
  std::printf("%s (defaults): chi2 %.10g -> %.10g (reference %.6g, ratio %.6f), %d iterations, %.2f s\n",
              ref.file, report->initial_chi2, report->final_chi2, ref.best_chi2,
              report->final_chi2 / ref.best_chi2, report->iterations, report->total_time_s);
}

INSTANTIATE_TEST_SUITE_P(Posegraph, ReferenceDataset, ::testing::ValuesIn(kReferenceGraphs),
                         [](const auto& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

class EdgesOnlyDataset : public ::testing::TestWithParam<const char*> {};

TEST_P(EdgesOnlyDataset, SpanningTreeInitialisedBatchConverges) {
  if (!std::filesystem::is_directory(posegraphDir())) {
    GTEST_SKIP() << "no dataset folder at " << posegraphDir().string();
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto graph = io::readGraphFile(posegraphDir() / GetParam());
  ASSERT_TRUE(graph.ok()) << graph.error();
  EXPECT_TRUE(graph->initial.empty()) << GetParam() << " has VERTEX records";
  auto initial = core::initializeSpanningTree(*graph, false);
  ASSERT_TRUE(initial.ok()) << initial.error();
  ASSERT_EQ(initial->size(), graph->vertexIds().size());
  BatchRun run;
  runBatch(*graph, *initial, &run);
  if (HasFatalFailure()) return;
  const double seconds = secondsSince(t0);

  EXPECT_TRUE(run.stats.converged) << run.stats.message;
  EXPECT_LT(run.stats.iterations, core::BackendOptions().max_iterations);
  // The odometry-chain guess is far from consistent with the loop closures; the optimum is
  // orders of magnitude better.
  EXPECT_LT(run.final_chi2, 0.01 * run.initial_chi2);
  // ...and it is the good basin: no worse than from the chordal initialisation (which these
  // graphs have no reference for; measured: the two agree to 1e-9).
  auto chordal = core::initializeChordal(*graph);
  ASSERT_TRUE(chordal.ok()) << chordal.error();
  BatchRun from_chordal;
  runBatch(*graph, *chordal, &from_chordal);
  if (HasFatalFailure()) return;
  EXPECT_LE(run.final_chi2, 1.005 * from_chordal.final_chi2);
  RecordProperty("initial_chi2", std::to_string(run.initial_chi2));
  RecordProperty("final_chi2", std::to_string(run.final_chi2));
  RecordProperty("final_chi2_from_chordal", std::to_string(from_chordal.final_chi2));
  RecordProperty("iterations", run.stats.iterations);
  RecordProperty("seconds", std::to_string(seconds));
  std::printf("%s (spanning tree): chi2 %.10g -> %.10g, %d iterations, %.2f s\n", GetParam(), run.initial_chi2,
              run.final_chi2, run.stats.iterations, seconds);
}

INSTANTIATE_TEST_SUITE_P(Posegraph, EdgesOnlyDataset, ::testing::ValuesIn(kEdgesOnlyGraphs),
                         [](const auto& info) {
                           std::string name = info.param;
                           name = name.substr(0, name.find('.'));
                           return name;
                         });

}  // namespace
}  // namespace omnimapper::backend
