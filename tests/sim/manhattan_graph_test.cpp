// sim::generateManhattanGraph: the numbers generate-graph wrote before the
// generator moved into the library (same seed -> same graph), its structure,
// and option errors.
#include "omnimapper/sim/manhattan_graph.h"

#include <gtest/gtest.h>

namespace omnimapper::sim {
namespace {

ManhattanGraphOptions smallOptions() {
  ManhattanGraphOptions o;
  o.poses = 60;
  o.seed = 5;
  o.min_loop_gap = 10;
  return o;
}

TEST(ManhattanGraphTest, SameSeedGivesTheGraphGenerateGraphWroteBefore) {
  // `omnimapper generate-graph -o g.g2o --poses 60 --seed 5 --min-loop-gap 10`
  // before the move: 63 edges, 4 loop closures, and these values (%.17g).
  auto g = generateManhattanGraph(smallOptions());
  ASSERT_TRUE(g.ok()) << g.error();
  ASSERT_EQ(g->graph.edges.size(), 63u);
  EXPECT_EQ(g->loop_closures, 4u);
  const core::PoseGraphEdge& first = g->graph.edges.front();
  EXPECT_EQ(first.from, 0u);
  EXPECT_EQ(first.to, 1u);
  EXPECT_DOUBLE_EQ(first.z2.x(), 0.98533961804381387);
  EXPECT_DOUBLE_EQ(first.z2.y(), 0.0037153659893219577);
  EXPECT_DOUBLE_EQ(first.z2.theta(), -0.018443784404830077);
  const core::PoseGraphEdge& last = g->graph.edges.back();
  EXPECT_EQ(last.from, 48u);
  EXPECT_EQ(last.to, 59u);
  EXPECT_DOUBLE_EQ(last.z2.x(), 1.0198902423597129);
  EXPECT_DOUBLE_EQ(last.z2.y(), -0.049441703120634825);
  EXPECT_DOUBLE_EQ(last.z2.theta(), 1.5651168011878271);
  const core::Pose2 end = g->graph.initial.pose2(core::X(59));
  EXPECT_DOUBLE_EQ(end.x(), -0.62976742125170049);
  EXPECT_DOUBLE_EQ(end.y(), 5.5041660678668718);
  EXPECT_DOUBLE_EQ(end.theta(), 1.524016596223732);
  EXPECT_DOUBLE_EQ(first.information(0, 0), 1.0 / (0.05 * 0.05));
  EXPECT_DOUBLE_EQ(first.information(2, 2), 1.0 / (0.01 * 0.01));
}

TEST(ManhattanGraphTest, TruthIsAUnitStepGridWalkAndLoopsCloseRevisits) {
  ManhattanGraphOptions o = smallOptions();
  o.poses = 400;
  auto g = generateManhattanGraph(o);
  ASSERT_TRUE(g.ok()) << g.error();
  const core::Values& truth = g->ground_truth.initial;
  ASSERT_EQ(truth.size(), 400u);
  EXPECT_TRUE(g->ground_truth.edges.empty());
  for (std::uint64_t i = 1; i < 400; ++i) {
    const core::Pose2 step = truth.pose2(core::X(i - 1)).between(truth.pose2(core::X(i)));
    EXPECT_NEAR(step.translation().norm(), 1.0, 1e-9) << i;
  }
  std::size_t odometry = 0, loops = 0;
  for (const core::PoseGraphEdge& e : g->graph.edges) {
    if (e.to == e.from + 1) {
      ++odometry;
      continue;
    }
    ++loops;
    EXPECT_GT(e.to, e.from + 10);
    EXPECT_LE((truth.pose2(core::X(e.from)).translation() - truth.pose2(core::X(e.to)).translation())
                  .norm(),
              o.loop_radius);
  }
  EXPECT_EQ(odometry, 399u);
  EXPECT_EQ(loops, g->loop_closures);
  EXPECT_GT(loops, 0u);
  // Another seed, another walk.
  o.seed = 6;
  auto other = generateManhattanGraph(o);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(other->graph.edges.front().z2.x(), g->graph.edges.front().z2.x());
}

TEST(ManhattanGraphTest, InvalidOptionsAreErrors) {
  ManhattanGraphOptions o;
  o.poses = 1;
  EXPECT_FALSE(generateManhattanGraph(o).ok());
  o = ManhattanGraphOptions();
  o.sigma_xy = 0.0;
  EXPECT_FALSE(generateManhattanGraph(o).ok());
  o = ManhattanGraphOptions();
  o.min_loop_gap = 0;
  EXPECT_FALSE(generateManhattanGraph(o).ok());
}

}  // namespace
}  // namespace omnimapper::sim
