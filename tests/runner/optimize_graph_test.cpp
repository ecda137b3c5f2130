// runner::optimizeGraph on a small generated Manhattan graph: the report's
// sizes, chi2 going down, the incremental replay's latency and chi2 fields,
// the JSON form, and a non-finite chi2 refused by toJson.
#include "omnimapper/runner/optimize_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <vector>

#include "omnimapper/io/graph_file.h"
#include "omnimapper/sim/manhattan_graph.h"

namespace omnimapper::runner {
namespace {

sim::ManhattanGraph smallGraph() {
  sim::ManhattanGraphOptions o;
  o.poses = 150;
  o.seed = 3;
  auto g = sim::generateManhattanGraph(o);
  EXPECT_TRUE(g.ok()) << g.error();
  return std::move(g).value();
}

// Largest position error of `estimates` against the true poses, after moving
// the estimate so that X(0) coincides (the graph's gauge is its first pose).
double maxPositionError(const core::Values& estimates, const core::PoseGraph& truth,
                        std::size_t n) {
  const core::Pose2 align = truth.initial.pose2(core::X(0)) * estimates.pose2(core::X(0)).inverse();
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const core::Pose2 e = align * estimates.pose2(core::X(i));
    worst = std::max(worst, (e.translation() - truth.initial.pose2(core::X(i)).translation()).norm());
  }
  return worst;
}

TEST(OptimizeGraphTest, BatchReportsTheGraphAndAnImprovedChi2) {
  const sim::ManhattanGraph g = smallGraph();
  ASSERT_GT(g.loop_closures, 0u);
  OptimizeOptions o;
  auto r = optimizeGraph(g.graph, o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->mode, OptimizeMode::kBatch);
  EXPECT_EQ(r->dimension, 2);
  EXPECT_EQ(r->vertices, 150u);
  EXPECT_EQ(r->edges, 149u + g.loop_closures);
  EXPECT_EQ(r->repaired_edges, 0u);
  EXPECT_GT(r->iterations, 0);
  EXPECT_GT(r->initial_chi2, r->final_chi2);
  // At the optimum chi2 is near its expectation, the degrees of freedom.
  const double dof = 3.0 * static_cast<double>(r->edges) - 3.0 * (150.0 - 1.0);
  EXPECT_LT(r->final_chi2, 3.0 * dof);
  EXPECT_FALSE(r->update_latency.has_value());
  EXPECT_FALSE(r->chi2_after_last_update.has_value());
  EXPECT_GE(r->total_time_s, r->time_s);
  EXPECT_EQ(r->estimates.size(), 150u);
  EXPECT_LT(maxPositionError(r->estimates, g.ground_truth, 150),
            maxPositionError(g.graph.initial, g.ground_truth, 150));
}

TEST(OptimizeGraphTest, IncrementalReportsLatencyAndBothChi2) {
  const sim::ManhattanGraph g = smallGraph();
  OptimizeOptions o;
  o.mode = OptimizeMode::kIncremental;
  o.backend.window_size = 10;
  auto r = optimizeGraph(g.graph, o);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_TRUE(r->update_latency.has_value());
  EXPECT_EQ(r->update_latency->updates, 150u);
  EXPECT_LE(r->update_latency->median_ms, r->update_latency->p95_ms);
  EXPECT_LE(r->update_latency->p95_ms, r->update_latency->max_ms);
  ASSERT_TRUE(r->chi2_after_last_update.has_value());
  EXPECT_LE(r->final_chi2, *r->chi2_after_last_update * (1.0 + 1e-9));
  auto batch = optimizeGraph(g.graph, OptimizeOptions());
  ASSERT_TRUE(batch.ok());
  // The final batch reaches the batch optimum.
  EXPECT_NEAR(r->final_chi2, batch->final_chi2, 1e-3 * batch->final_chi2);

  auto text = toJson(*r);
  ASSERT_TRUE(text.ok()) << text.error();
  const nlohmann::ordered_json json = nlohmann::ordered_json::parse(*text);
  EXPECT_EQ(json.at("mode"), "incremental");
  EXPECT_EQ(json.at("vertices"), 150);
  EXPECT_EQ(json.at("final_chi2").get<double>(), r->final_chi2);
  EXPECT_EQ(json.at("chi2_after_final_batch").get<double>(), r->final_chi2);
  EXPECT_EQ(json.at("chi2_after_last_update").get<double>(), *r->chi2_after_last_update);
  for (const char* key : {"median", "p95", "max"}) {
    EXPECT_TRUE(json.at("update_latency_ms").contains(key)) << key;
  }
  EXPECT_NE(formatReport(*r).find("update latency  median "), std::string::npos);
}

TEST(OptimizeGraphTest, JsonOfBatchHasTheDocumentedKeysAndRefusesNan) {
  const sim::ManhattanGraph g = smallGraph();
  auto r = optimizeGraph(g.graph, OptimizeOptions());
  ASSERT_TRUE(r.ok()) << r.error();
  auto text = toJson(*r);
  ASSERT_TRUE(text.ok()) << text.error();
  const nlohmann::ordered_json json = nlohmann::ordered_json::parse(*text);
  std::vector<std::string> keys;
  for (const auto& [key, value] : json.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"input", "mode", "vertices", "edges", "initial_chi2",
                                            "final_chi2", "iterations", "time_s", "total_time_s",
                                            "warnings"}));
  OptimizeReport diverged = *r;
  diverged.final_chi2 = std::numeric_limits<double>::quiet_NaN();
  auto refused = toJson(diverged);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("final_chi2 is nan"), std::string::npos) << refused.error();
}

TEST(OptimizeGraphTest, FileVariantWritesTheResultAndNamesTheInput) {
  const sim::ManhattanGraph g = smallGraph();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("omnimapper_optimize_graph_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(io::writeG2o(dir / "in.g2o", g.graph).ok());
  auto r = optimizeGraphFile(dir / "in.g2o", io::GraphReadOptions(), OptimizeOptions(),
                             dir / "out.g2o");
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->input, (dir / "in.g2o").string());
  EXPECT_EQ(r->output, (dir / "out.g2o").string());
  auto back = io::readGraphFile(dir / "out.g2o");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->initial.size(), 150u);
  EXPECT_NE(formatReport(*r).find("written         " + (dir / "out.g2o").string()),
            std::string::npos);
  EXPECT_FALSE(optimizeGraphFile(dir / "missing.g2o", {}, OptimizeOptions()).ok());
  std::filesystem::remove_all(dir);
}

TEST(OptimizeGraphTest, InvalidOptionsAndNamesAreErrors) {
  EXPECT_FALSE(parseOptimizeMode("sliding").ok());
  EXPECT_EQ(*parseInitialGuess("auto"), InitialGuess::kAuto);
  EXPECT_EQ(*parseInitialGuess("none"), InitialGuess::kFile);  // the file's guess, never chordal
  EXPECT_EQ(*parseInitialGuess("file"), InitialGuess::kFile);
  EXPECT_FALSE(parseInitialGuess("random").ok());
  OptimizeOptions o;
  o.backend.max_iterations = 0;
  EXPECT_FALSE(optimizeGraph(smallGraph().graph, o).ok());
}

// The sliding window's active set is ordered by insertion, not by the
// variable slots' addresses, so the same graph gives the same bits whatever
// the heap already holds. (It came out of an unordered_set of pointers: a
// second optimisation in one process -- from Python, say -- differed from
// the first in the last digits of chi2.)
TEST(OptimizeGraphTest, IncrementalIsBitReproducibleWhateverTheHeapHolds) {
  const sim::ManhattanGraph g = smallGraph();
  OptimizeOptions o;
  o.mode = OptimizeMode::kIncremental;
  o.backend.window_size = 5;
  o.kernel = core::RobustKernel::parse("huber:1.0").value();
  auto first = optimizeGraph(g.graph, o);
  ASSERT_TRUE(first.ok()) << first.error();
  std::vector<std::unique_ptr<char[]>> clutter;
  for (int run = 0; run < 3; ++run) {
    // Allocations of assorted sizes move where the next slots land.
    for (int i = 0; i < 1000; ++i) clutter.emplace_back(new char[16 + 24 * (i % 7) + run]);
    auto again = optimizeGraph(g.graph, o);
    ASSERT_TRUE(again.ok()) << again.error();
    EXPECT_EQ(again->final_chi2, first->final_chi2) << "run " << run;
    EXPECT_EQ(*again->chi2_after_last_update, *first->chi2_after_last_update) << "run " << run;
    for (const auto& [key, v] : first->estimates) {
      ASSERT_EQ(again->estimates.at(key).value(), v.value()) << key << ", run " << run;
    }
  }
}

}  // namespace
}  // namespace omnimapper::runner
