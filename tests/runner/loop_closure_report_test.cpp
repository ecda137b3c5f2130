// The run summary's loop-closure precision / recall (src/runner/loop_closure_report.h)
// on a hand-made graph: a square loop driven once, one true and one false loop factor.
#include "loop_closure_report.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omnimapper/core/graph/key.h"

namespace omnimapper::runner::detail {
namespace {

using core::Pose3;
using core::Timestamp;

// The reference: 100 poses 1 s apart around a 20 x 20 m square, ending at the start.
core::Trajectory square() {
  core::Trajectory t;
  for (int k = 0; k <= 100; ++k) {
    const double s = 80.0 * k / 100.0;  // path length
    const int side = std::min(3, static_cast<int>(s / 20.0));
    const double f = s - 20.0 * side;
    const Eigen::Vector2d corners[] = {{0, 0}, {20, 0}, {20, 20}, {0, 20}, {0, 0}};
    const Eigen::Vector2d p = corners[side] + (corners[side + 1] - corners[side]) * (f / 20.0);
    const double yaw = side * M_PI / 2.0;
    EXPECT_TRUE(t.append(Timestamp::fromSeconds(k),
                         Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                               Eigen::Vector3d(p.x(), p.y(), 0.0)))
                    .ok());
  }
  return t;
}

core::GraphEdge loopEdge(core::FactorId id, int i, int j, const Pose3& z) {
  core::GraphEdge e;
  e.id = id;
  e.vertices = {core::Key('x', i), core::Key('x', j)};
  e.factor_type = "BetweenPose3";
  e.measurement.resize(7);
  z.toArray(e.measurement.data());
  e.loop_closure = true;
  return e;
}

TEST(LoopClosureReport, CountsTruePositivesAndFoundRevisits) {
  const core::Trajectory ref = square();
  core::HighLevelGraph graph;
  for (int k = 0; k <= 100; ++k) {
    core::GraphVertex v;
    v.key = core::Key('x', k);
    v.time = Timestamp::fromSeconds(k);
    graph.addVertex(v);
  }
  // Pose 99 (back at the start) to pose 1: the true relative pose, and one 2 m off.
  const Pose3 truth = ref.pose(1).between(ref.pose(99));
  graph.addEdge(loopEdge(1, 1, 99, truth));
  const Pose3 gt2 = ref.pose(2).between(ref.pose(98));
  graph.addEdge(
      loopEdge(2, 2, 98, Pose3(gt2.rotation(), gt2.translation() + Eigen::Vector3d(2, 0, 0))));
  // A non-loop edge is ignored.
  core::GraphEdge odo = loopEdge(3, 3, 4, ref.pose(3).between(ref.pose(4)));
  odo.loop_closure = false;
  graph.addEdge(odo);

  const LoopClosureCounts c = evaluateLoopClosures(graph, ref, ref);
  EXPECT_EQ(c.loops, 2u);
  EXPECT_EQ(c.true_positives, 1u);
  // One revisit: the last poses, within 5 m of the first ones, > 30 s later.
  EXPECT_EQ(c.revisits, 1u);
  EXPECT_EQ(c.revisits_found, 1u);

  // Without the true loop, the revisit is missed.
  graph.removeEdge(1);
  const LoopClosureCounts missed = evaluateLoopClosures(graph, ref, ref);
  EXPECT_EQ(missed.loops, 1u);
  EXPECT_EQ(missed.true_positives, 0u);
  EXPECT_EQ(missed.revisits, 1u);
  EXPECT_EQ(missed.revisits_found, 0u);
}

// Poses joined to the first only by null-motion links (or nothing) are
// counted; a loop factor that reaches them connects them again.
TEST(LoopClosureReport, CountsPosesNotConnectedByMeasurements) {
  std::map<Timestamp, core::Key> trajectory;
  for (int k = 0; k < 6; ++k) trajectory.emplace(Timestamp::fromSeconds(k), core::Key('x', k));
  core::HighLevelGraph graph;
  auto edge = [&graph](core::FactorId id, int i, int j, const std::string& plugin) {
    core::GraphEdge e;
    e.id = id;
    e.vertices = {core::Key('x', i), core::Key('x', j)};
    e.plugin = plugin;
    graph.addEdge(e);
  };
  core::GraphEdge anchor;
  anchor.id = 100;
  anchor.vertices = {core::Key('x', 3)};
  anchor.plugin = "anchor";
  graph.addEdge(anchor);
  edge(1, 0, 1, "vo");
  edge(2, 1, 2, "vo");
  edge(3, 2, 3, "null_motion");
  edge(4, 3, 4, "vo");
  edge(5, 4, 5, "vo");
  EXPECT_EQ(countUnconnectedPoses(graph, trajectory), 3u);
  core::GraphEdge gps;  // an absolute measurement places the second group
  gps.id = 101;
  gps.vertices = {core::Key('x', 5)};
  gps.plugin = "gps";
  graph.addEdge(gps);
  EXPECT_EQ(countUnconnectedPoses(graph, trajectory), 0u);
  graph.removeEdge(101);
  EXPECT_EQ(countUnconnectedPoses(graph, trajectory), 3u);
  edge(6, 0, 4, "vo");  // a loop closure into the second group
  EXPECT_EQ(countUnconnectedPoses(graph, trajectory), 0u);
  EXPECT_EQ(countUnconnectedPoses(graph, {}), 0u);
}

}  // namespace
}  // namespace omnimapper::runner::detail
