// The g2o_graph pseudo-dataset: the reader's element order and payloads, the
// graph_odometry answers (including an inverted chain edge), the errors, and
// a batch `run` through runner::runMapping on small generated 2D and 3D
// graphs that reaches the χ² of the `omnimapper optimize` batch path.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "ceres_mapper.h"
#include "g2o_graph_run.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/core/mapper/sensor_frames.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/g2o_graph_plugins.h"
#include "omnimapper/plugins/g2o_graph_reader.h"
#include "omnimapper/runner/run_mapping.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;
using core::Timestamp;
using ::testing::HasSubstr;

// 4 vertices; chain 0-1, 1-2 (plus a second 2->1 edge), 2-3; loop 0-3.
constexpr const char* kSmall2d =
    "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 2 2 0 0.5\nVERTEX_SE2 3 2 1 1.5\n"
    "EDGE_SE2 0 1 1 0 0 100 0 0 100 0 400\n"
    "EDGE_SE2 1 2 1 0 0.5 100 0 0 100 0 400\n"
    "EDGE_SE2 0 3 2 1 1.5 10 0 0 10 0 40\n"
    "EDGE_SE2 2 1 -1 0 -0.5 50 0 0 50 0 200\n"
    "EDGE_SE2 2 3 0.9 0.5 1.0 100 0 0 100 0 400\n";

std::unique_ptr<G2oGraphReader> openFile(const fs::path& file, double period = 1.0) {
  G2oGraphOptions o;
  o.file = file;
  o.period_s = period;
  return omnimapper::testing::valueOrNull(G2oGraphReader::open(o));
}

using omnimapper::testing::drain;

TEST(G2oGraphReaderTest, VerticesAndEdgesInStampOrder) {
  const fs::path dir = testing::scratchDir("g2o_graph_order");
  testing::writeFile(dir / "small.g2o", kSmall2d);
  auto r = openFile(dir / "small.g2o", 0.5);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), std::vector<std::string>{"graph"});
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 9u);
  EXPECT_EQ(r->extent()->elements, 9u);
  EXPECT_EQ(r->extent()->span.end, Timestamp::fromSeconds(1.5));
  // (is_edge, from, to or vertex id, chain, stamp in s)
  struct Want {
    bool edge;
    std::uint64_t a, b;
    bool chain;
    double t;
  };
  const Want want[] = {{false, 0, 0, false, 0.0}, {true, 0, 1, true, 0.5},
                       {false, 1, 1, false, 0.5}, {true, 1, 2, true, 1.0},
                       {true, 2, 1, false, 1.0},  {false, 2, 2, false, 1.0},
                       {true, 2, 3, true, 1.5},   {true, 0, 3, false, 1.5},
                       {false, 3, 3, false, 1.5}};
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Want& w = want[i];
    EXPECT_EQ(all[i].id, i);
    EXPECT_EQ(all[i].sensor, "graph");
    EXPECT_EQ(all[i].stamp, Timestamp::fromSeconds(w.t)) << i;
    if (w.edge) {
      auto e = all[i].rawAs<G2oEdgeData>();
      ASSERT_TRUE(e) << i;
      EXPECT_EQ(e->from, w.a) << i;
      EXPECT_EQ(e->to, w.b) << i;
      EXPECT_EQ(e->chain, w.chain) << i;
      EXPECT_EQ(e->dimension, 2);
      EXPECT_EQ(e->to_stamp, Timestamp::fromSeconds(0.5 * static_cast<double>(w.b)));
    } else {
      auto v = all[i].rawAs<G2oVertexData>();
      ASSERT_TRUE(v) << i;
      EXPECT_EQ(v->id, w.a);
      ASSERT_TRUE(v->initial);
    }
  }
  auto loop = all[7].rawAs<G2oEdgeData>();
  EXPECT_NEAR(loop->z2.theta(), 1.5, 1e-15);
  EXPECT_EQ(loop->information(2, 2), 40.0);
  EXPECT_FALSE(r->next("gps").ok());
}

TEST(G2oGraphReaderTest, Errors) {
  const fs::path dir = testing::scratchDir("g2o_graph_errors");
  G2oGraphOptions o;
  o.file = dir / "none.g2o";
  EXPECT_THAT(G2oGraphReader::open(o).error(), HasSubstr("none.g2o"));
  testing::writeFile(dir / "bad.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0\n");
  o.file = dir / "bad.g2o";
  EXPECT_THAT(G2oGraphReader::open(o).error(), HasSubstr("bad.g2o:2: EDGE_SE2 expects 11 numbers"));
  testing::writeFile(dir / "self.g2o",
                     "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 1 1 0 0 1 0 0 1 0 1\n");
  o.file = dir / "self.g2o";
  EXPECT_THAT(G2oGraphReader::open(o).error(), HasSubstr("vertex 1 to itself"));
  core::PluginRegistry registry;
  ASSERT_TRUE(registerG2oGraphPlugins(registry).ok());
  core::ParameterMap p("dataset.params");
  p.set("path", (dir / "self.g2o").string());
  p.set("period", 0.0, 4);
  EXPECT_THAT(registry.createDatasetReader("g2o_graph", "dataset", p).error(),
              HasSubstr("dataset.params.period (line 4): 0 is out of range (0, 1e+06]"));
  core::ParameterMap q("plugins.e.params");
  q.set("robust", "hubr:1", 9);
  EXPECT_THAT(registry.createMeasurementPlugin("graph_edges", "e", q).error(),
              HasSubstr("plugins.e.params.robust (line 9)"));
  core::ParameterMap unknown("plugins.c.params");
  unknown.set("period", 1.0);
  EXPECT_THAT(registry.createPosePlugin("graph_odometry", "c", unknown).error(),
              HasSubstr("period"));
}

// A Mapper on a real backend for driving the plugins by hand.
std::unique_ptr<core::Mapper> makeMapper(int dimension) {
  return testing::makeCeresMapper(dimension);
}

TEST(GraphOdometryTest, AnswersFromChainEdgesAndInvertsReversedOnes) {
  const fs::path dir = testing::scratchDir("g2o_graph_odo");
  // The chain edge of 0, 1 is stored 1 -> 0.
  testing::writeFile(
      dir / "rev.g2o",
      "EDGE_SE2 1 0 -1 0.5 -0.3 100 10 0 200 0 400\nEDGE_SE2 1 2 1 0 0 100 0 0 100 0 100\n");
  auto reader = openFile(dir / "rev.g2o");
  auto plugin = GraphOdometryPlugin::create("chain", core::ParameterMap());
  ASSERT_TRUE(plugin.ok()) << plugin.error();
  auto mapper = makeMapper(2);
  ASSERT_TRUE((*plugin)->start(*mapper).ok());
  const Timestamp t0, t1 = Timestamp::fromSeconds(1.0), t2 = Timestamp::fromSeconds(2.0);
  EXPECT_EQ((*plugin)->relativePose(t0, t1).kind, core::RelativeMotion::Kind::kNotYetAvailable);
  for (const auto& e : drain(*reader)) {
    ASSERT_TRUE((*plugin)->process(e).ok());
    if (e.stamp == t1) break;
  }
  const core::RelativeMotion m = (*plugin)->relativePose(t0, t1);
  ASSERT_TRUE(m.isAvailable());
  const core::Pose2 z(-1, 0.5, -0.3);
  const core::Pose2 T = m.T_b0_b1.pose2();
  EXPECT_NEAR((T.translation() - z.inverse().translation()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(T.theta(), 0.3, 1e-15);
  Eigen::Matrix3d info;
  info << 100, 10, 0, 10, 200, 0, 0, 0, 400;
  const Eigen::Matrix3d ad = z.Adjoint();
  EXPECT_NEAR((m.covariance - ad * info.inverse() * ad.transpose()).norm(), 0.0, 1e-15);
  // Not yet: the (1, 2) chain edge comes with t2's elements; never: not consecutive.
  EXPECT_EQ((*plugin)->relativePose(t1, t2).kind, core::RelativeMotion::Kind::kNotYetAvailable);
  EXPECT_EQ((*plugin)->relativePose(t0, t2).kind, core::RelativeMotion::Kind::kNever);
  EXPECT_EQ((*plugin)->chainEdges(), 1u);
  // A 2D graph in a 3D map is refused.
  auto plugin3 = GraphOdometryPlugin::create("chain3", core::ParameterMap());
  auto mapper3 = makeMapper(3);
  ASSERT_TRUE((*plugin3)->start(*mapper3).ok());
  auto r2 = openFile(dir / "rev.g2o");
  EXPECT_THAT((*plugin3)->process(drain(*r2).front()).message(),
              HasSubstr("the graph is 2D but mapper.dimension is 3"));
}

// A noisy 2D or 3D pose graph: a loop-shaped walk of n poses, odometry edges
// and a loop closure to each pose 8 steps back every 5 poses; the vertices
// are the composed noisy odometry (as `generate-graph` writes them).
core::PoseGraph makeGraph(int dimension, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  core::PoseGraph g;
  g.dimension = dimension;
  std::vector<core::Pose3> truth{core::Pose3()};
  for (int i = 1; i < n; ++i) {
    core::Pose3::Tangent step;
    step << 1.0, 0.0, dimension == 3 ? 0.05 : 0.0, dimension == 3 ? 0.02 : 0.0,
        dimension == 3 ? 0.03 : 0.0, 2.0 * 3.14159265358979 / 12.0;
    truth.push_back(truth.back() * core::Pose3::Exp(step));
  }
  auto noisy = [&](const core::Pose3& T) {
    core::Pose3::Tangent d;
    d << 0.05 * noise(rng), 0.05 * noise(rng), dimension == 3 ? 0.05 * noise(rng) : 0.0,
        dimension == 3 ? 0.01 * noise(rng) : 0.0, dimension == 3 ? 0.01 * noise(rng) : 0.0,
        0.01 * noise(rng);
    return T * core::Pose3::Exp(d);
  };
  auto addEdge = [&](int a, int b) {
    core::PoseGraphEdge e;
    e.from = static_cast<std::uint64_t>(a);
    e.to = static_cast<std::uint64_t>(b);
    const core::Pose3 z = noisy(truth[a].between(truth[b]));
    if (dimension == 2) {
      e.z2 = core::Pose2(z.translation().x(), z.translation().y(),
                         Eigen::AngleAxisd(z.rotation()).angle() *
                             Eigen::AngleAxisd(z.rotation()).axis().z());
      e.information = Eigen::Vector3d(400, 400, 10000).asDiagonal();
    } else {
      e.z3 = z;
      Eigen::Matrix<double, 6, 1> d;
      d << 400, 400, 400, 40000, 40000, 40000;
      e.information = d.asDiagonal();
    }
    g.edges.push_back(e);
  };
  for (int i = 1; i < n; ++i) addEdge(i - 1, i);
  for (int i = 8; i < n; i += 5) addEdge(i - 8, i);
  // Vertices: the odometry composed from the origin.
  core::Pose3 pose;
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const core::PoseGraphEdge& e = g.edges[static_cast<std::size_t>(i - 1)];
      pose = dimension == 2 ? pose * core::liftToPose3(e.z2) : pose * e.z3;
    }
    const core::Key k = core::X(static_cast<std::uint64_t>(i));
    if (dimension == 2) {
      const double yaw = std::atan2(pose.rotationMatrix()(1, 0), pose.rotationMatrix()(0, 0));
      g.initial.insert(k, core::Variable::fromPose2(
                              core::Pose2(pose.translation().x(), pose.translation().y(), yaw)));
    } else {
      g.initial.insert(k, core::Variable::fromPose3(pose));
    }
  }
  return g;
}

TEST(G2oGraphRunTest, BatchRunReachesTheOptimizeChi2) {
  for (int dimension : {2, 3}) {
    const fs::path dir = testing::scratchDir("g2o_graph_run" + std::to_string(dimension));
    const core::PoseGraph g = makeGraph(dimension, 40, 3 + dimension);
    const fs::path file = dir / "synthetic.g2o";
    ASSERT_TRUE(io::writeG2o(file, g).ok());
    auto summary = testing::runConfig(testing::backendOnlyConfig(file, dimension, dir / "out", 0.1),
                                      "run.yaml");
    ASSERT_TRUE(summary.ok() && summary->status.ok());
    EXPECT_EQ(summary->poses, 40u);
    EXPECT_EQ(summary->factors_by_plugin["chain"], 39u);
    EXPECT_EQ(summary->factors_by_plugin["edges"], g.edges.size() - 39u);
    EXPECT_EQ(summary->factors_by_plugin.count("null_motion"), 0u);
    EXPECT_EQ(summary->loop_closures, g.edges.size() - 39u);
    auto optimized = testing::optimizeBatch(file);
    ASSERT_TRUE(optimized.ok());
    const double reference = optimized->final_chi2;
    EXPECT_GT(reference, 1.0);
    EXPECT_NEAR(summary->final_chi2, reference, 1e-6 * reference) << dimension << "D";
  }
}

}  // namespace
}  // namespace omnimapper::plugins
