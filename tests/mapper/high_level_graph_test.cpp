// HighLevelGraph: vertices, edges, clusters, queries, removal and exports.
#include "omnimapper/core/graph/high_level_graph.h"

#include <gtest/gtest.h>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/prior_factor.h"

namespace omnimapper::core {
namespace {

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

HighLevelGraph sampleGraph() {
  HighLevelGraph g;
  for (int i = 0; i < 3; ++i) {
    g.addVertex({X(i), VariableType::pose2(), Variable::fromPose2(Pose2(i, 0, 0)), i != 0, sec(i)});
    g.addToCluster(sec(i), X(i));
  }
  g.addVertex(
      {V(1), VariableType::vector(2), Variable::fromVector(Eigen::Vector2d(1, 0)), true, sec(1)});
  g.addToCluster(sec(1), V(1));
  g.addVertex({L(0), VariableType::point2(), Variable::fromPoint2(Eigen::Vector2d(5, 5)), true,
               std::nullopt});

  const NoiseModel n3 = *NoiseModel::fromSigmas(Eigen::Vector3d(0.1, 0.2, 0.3));
  BetweenPose2Factor odom01(X(0), X(1), Pose2(1, 0, 0), n3);
  BetweenPose2Factor odom12(X(1), X(2), Pose2(1, 0, 0), n3);
  BetweenPose2Factor loop(X(0), X(2), Pose2(2, 0, 0), n3);
  PriorFactor prior(X(0), Variable::fromPose2(Pose2()), n3);
  FactorMetadata m;
  m.plugin = "odom";
  m.time = TimeRange::between(sec(0), sec(1));
  g.addEdge(makeGraphEdge(10, odom01, m, {}));
  m.time = TimeRange::between(sec(1), sec(2));
  m.source_elements = {7, 8};
  g.addEdge(makeGraphEdge(11, odom12, m, {}));
  FactorMetadata lm;
  lm.plugin = "scan \"matcher\"\n";  // needs escaping in both exports
  lm.loop_closure = true;
  lm.source_elements = {3, 99};
  g.addEdge(makeGraphEdge(12, loop, lm, TimeRange::between(sec(0), sec(2))));
  FactorMetadata pm;
  pm.plugin = "anchor";
  g.addEdge(makeGraphEdge(13, prior, pm, TimeRange::at(sec(0))));
  return g;
}

TEST(HighLevelGraphTest, EdgesKeepMeasurementCovarianceAndProvenance) {
  const HighLevelGraph g = sampleGraph();
  ASSERT_EQ(g.numVertices(), 5u);
  ASSERT_EQ(g.numEdges(), 4u);
  const GraphEdge* e = g.edge(11);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->factor_type, "BetweenPose2");
  EXPECT_EQ(e->vertices, (std::vector<Key>{X(1), X(2)}));
  EXPECT_TRUE(e->measurement.isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_NEAR(e->covariance(1, 1), 0.04, 1e-12);
  EXPECT_EQ(e->source_elements, (std::vector<ElementId>{7, 8}));
  EXPECT_EQ(e->time.start, sec(1));
  EXPECT_EQ(e->time.end, sec(2));
  EXPECT_EQ(e->plugin, "odom");
  EXPECT_TRUE(g.edge(12)->loop_closure);
  EXPECT_EQ(g.numLoopClosures(), 1u);
  EXPECT_FALSE(g.vertex(X(0))->optimisable);
}

TEST(HighLevelGraphTest, QueriesByTimeTypeAndPlugin) {
  const HighLevelGraph g = sampleGraph();
  EXPECT_EQ(g.verticesOfKind(VariableKind::kPose2).size(), 3u);
  EXPECT_EQ(g.verticesOfKind(VariableKind::kPoint2).size(), 1u);
  EXPECT_EQ(g.verticesInTime({sec(0.5), sec(1.5)}).size(), 2u);  // x1, v1
  EXPECT_EQ(g.edgesOfPlugin("odom").size(), 2u);
  EXPECT_EQ(g.edgesOfPlugin("nobody").size(), 0u);
  EXPECT_EQ(g.edgesOfType("BetweenPose2").size(), 3u);
  // Overlap semantics: [1.5, 1.8] touches odom 1-2 and the loop 0-2.
  const auto in_time = g.edgesInTime({sec(1.5), sec(1.8)});
  ASSERT_EQ(in_time.size(), 2u);
  EXPECT_EQ(in_time[0]->id, 11u);
  EXPECT_EQ(in_time[1]->id, 12u);
  EXPECT_EQ(g.edgesOf(X(0)).size(), 3u);
  const VertexCluster* c = g.clusterAt(sec(1));
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->keys, (std::vector<Key>{X(1), V(1)}));
  EXPECT_EQ(g.clustersInTime({sec(0.5), sec(2)}).size(), 2u);
  const auto counts = g.edgeCountByPlugin();
  EXPECT_EQ(counts.at("odom"), 2u);
  EXPECT_EQ(counts.at("anchor"), 1u);
}

TEST(HighLevelGraphTest, RemovalKeepsIndicesConsistent) {
  HighLevelGraph g = sampleGraph();
  EXPECT_TRUE(g.removeEdge(11));
  EXPECT_FALSE(g.removeEdge(11));
  EXPECT_EQ(g.edgesOfPlugin("odom").size(), 1u);
  EXPECT_EQ(g.edgesOf(X(2)).size(), 1u);  // only the loop left
  EXPECT_TRUE(g.setEstimate(X(2), Variable::fromPose2(Pose2(9, 9, 0))));
  EXPECT_FALSE(g.setEstimate(X(9), Variable::fromPose2(Pose2())));
  EXPECT_NEAR(g.vertex(X(2))->estimate.pose2().x(), 9.0, 0.0);
}

TEST(HighLevelGraphTest, JsonEscapesAndContainsEverything) {
  const std::string json = sampleGraph().toJson();
  EXPECT_NE(json.find("\"plugin\":\"scan \\\"matcher\\\"\\n\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"key\":\"x1\""), std::string::npos);
  EXPECT_NE(json.find("\"type\":\"Vector2\""), std::string::npos);
  EXPECT_NE(json.find("\"source_elements\":[3,99]"), std::string::npos);
  EXPECT_NE(json.find("\"loop_closure\":true"), std::string::npos);
  EXPECT_NE(json.find("\"time\":{\"start_ns\":1000000000,\"end_ns\":2000000000}"),
            std::string::npos);
  EXPECT_NE(json.find("\"keys\":[\"x1\",\"v1\"]"), std::string::npos);
  EXPECT_NE(json.find("\"covariance\":[[0.010000000000000002,0,0],"), std::string::npos) << json;
  // No raw control characters inside string literals: every newline in the
  // text is structural (between elements), never inside quotes.
  bool in_string = false;
  for (std::size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '"' && (i == 0 || json[i - 1] != '\\')) in_string = !in_string;
    if (in_string) {
      EXPECT_GE(static_cast<unsigned char>(json[i]), 0x20) << "at " << i;
    }
  }
  EXPECT_FALSE(in_string);
  // Balanced structure.
  int depth = 0;
  for (char c : json) {
    if (c == '{' || c == '[') ++depth;
    if (c == '}' || c == ']') --depth;
    EXPECT_GE(depth, 0);
  }
  EXPECT_EQ(depth, 0);
}

TEST(HighLevelGraphTest, JsonEscapeHandlesControlCharacters) {
  EXPECT_EQ(jsonEscape("a\"b\\c"), "a\\\"b\\\\c");
  EXPECT_EQ(jsonEscape(std::string("\t\r\n\b\f", 5)), "\\t\\r\\n\\b\\f");
  EXPECT_EQ(jsonEscape(std::string("\x01\x1f", 2)), "\\u0001\\u001f");
  EXPECT_EQ(jsonEscape("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 passes through
}

TEST(HighLevelGraphTest, DotHasClustersBinaryEdgesAndFactorNodes) {
  const std::string dot = sampleGraph().toDot();
  EXPECT_EQ(dot.rfind("graph omnimapper {", 0), 0u);
  EXPECT_NE(dot.find("subgraph cluster_1"), std::string::npos);
  EXPECT_NE(dot.find("\"x0\" -- \"x1\""), std::string::npos);
  EXPECT_NE(dot.find("color=red"), std::string::npos);             // the loop closure
  EXPECT_NE(dot.find("\"f13\" [shape=point"), std::string::npos);  // the unary prior
  EXPECT_NE(dot.find("\"f13\" -- \"x0\""), std::string::npos);
  EXPECT_NE(dot.find("scan \\\"matcher\\\"\\n"), std::string::npos);
  EXPECT_NE(dot.find("fillcolor=lightgrey"), std::string::npos);  // x0 not optimisable
}

}  // namespace
}  // namespace omnimapper::core
