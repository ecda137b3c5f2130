// Mapper: symbol-at-time creation and lookup, chain connectivity with several
// continuous sources and with none, the queueing window, waiting for sources,
// addFactor validation, non-pose variables and clusters, snapshots.
#include "omnimapper/core/mapper/mapper.h"

#include <gtest/gtest.h>

#include <deque>
#include <set>

#include "fake_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "test_sources.h"

namespace omnimapper::core {
namespace {

using testing::ExactOdometry;
using testing::FakeBackend;
using testing::groundTruth3;
using testing::RecordingOutput;

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

struct Fixture {
  explicit Fixture(MapperOptions options = {}, bool solve = true) {
    auto backend = std::make_unique<FakeBackend>(solve);
    fake = backend.get();
    auto m = Mapper::create(options, std::move(backend));
    EXPECT_TRUE(m.ok()) << m.error();
    mapper = std::move(m).value();
  }
  std::unique_ptr<Mapper> mapper;
  FakeBackend* fake = nullptr;
};

NoiseModel iso(int dim, double sigma) { return *NoiseModel::isotropic(dim, sigma); }

FactorMetadata meta(const std::string& plugin) {
  FactorMetadata m;
  m.plugin = plugin;
  return m;
}

// Every committed pose reachable from the first through graph edges.
bool chainConnected(const HighLevelGraph& g, const std::map<Timestamp, Key>& trajectory) {
  if (trajectory.empty()) return true;
  std::set<Key> seen{trajectory.begin()->second};
  std::deque<Key> todo{trajectory.begin()->second};
  while (!todo.empty()) {
    const Key k = todo.front();
    todo.pop_front();
    for (const GraphEdge* e : g.edgesOf(k)) {
      for (Key o : e->vertices) {
        if (seen.insert(o).second) todo.push_back(o);
      }
    }
  }
  for (const auto& [t, k] : trajectory) {
    if (!seen.count(k)) return false;
  }
  return true;
}

TEST(MapperTest, CreateRejectsBadOptionsAndNullBackend) {
  MapperOptions o;
  o.dimension = 4;
  auto m = Mapper::create(o, std::make_unique<FakeBackend>());
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().find("dimension"), std::string::npos);
  o.dimension = 3;
  o.commit_delay_s = -1.0;
  m = Mapper::create(o, std::make_unique<FakeBackend>());
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().find("commit_delay"), std::string::npos);
  EXPECT_FALSE(Mapper::create(MapperOptions{}, nullptr).ok());
}

TEST(MapperTest, SymbolAtTimeCreatesOncePerStampAndLooksUp) {
  Fixture f;
  Mapper& m = *f.mapper;
  EXPECT_FALSE(m.findSymbolAtTime(sec(1.0)).has_value());
  const Key a = m.getSymbolAtTime(sec(1.0));
  const Key b = m.getSymbolAtTime(sec(2.0));
  EXPECT_EQ(a, X(0));
  EXPECT_EQ(b, X(1));
  EXPECT_EQ(m.getSymbolAtTime(sec(1.0)), a);  // same stamp, same key
  EXPECT_EQ(m.findSymbolAtTime(sec(2.0)), b);
  EXPECT_FALSE(
      m.findSymbolAtTime(Timestamp(sec(2.0).nanoseconds() + 1)).has_value());  // exact match
  EXPECT_EQ(m.timeOf(b), sec(2.0));
  EXPECT_FALSE(m.timeOf(L(0)).has_value());
  EXPECT_EQ(m.statistics().poses, 2u);
  // Out of order creation is fine: keys count creations, not time order.
  EXPECT_EQ(m.getSymbolAtTime(sec(0.5)), X(2));
}

TEST(MapperTest, SymbolAtTimeToleranceReusesNearestPose) {
  MapperOptions o;
  o.time_tolerance_ns = 1000;
  Fixture f(o);
  const Key a = f.mapper->getSymbolAtTime(Timestamp(1'000'000));
  EXPECT_EQ(f.mapper->getSymbolAtTime(Timestamp(1'000'600)), a);
  EXPECT_EQ(f.mapper->getSymbolAtTime(Timestamp(999'000)), a);  // exactly at the tolerance
  EXPECT_NE(f.mapper->getSymbolAtTime(Timestamp(1'002'000)), a);
  EXPECT_EQ(f.mapper->statistics().poses, 2u);
}

TEST(MapperTest, NewPoseInitialisedFromSourceElseFromNearestPose) {
  MapperOptions o;
  o.initial_pose3 = groundTruth3(sec(1.0));
  {
    Fixture f(o);
    f.mapper->addPoseSource(std::make_shared<ExactOdometry>("odom", 3));
    const Key k0 = f.mapper->getSymbolAtTime(sec(1.0));
    EXPECT_TRUE(f.mapper->estimate(k0)->pose3().isApprox(groundTruth3(sec(1.0)), 1e-12));
    const Key k1 = f.mapper->getSymbolAtTime(sec(2.5));  // forward from 1.0
    EXPECT_TRUE(f.mapper->estimate(k1)->pose3().isApprox(groundTruth3(sec(2.5)), 1e-9));
    const Key k2 = f.mapper->getSymbolAtTime(sec(0.2));  // backward from 1.0 (inverse motion)
    EXPECT_TRUE(f.mapper->estimate(k2)->pose3().isApprox(groundTruth3(sec(0.2)), 1e-9));
    const Key k3 = f.mapper->getSymbolAtTime(sec(2.0));  // nearest is 2.5 (backward)
    EXPECT_TRUE(f.mapper->estimate(k3)->pose3().isApprox(groundTruth3(sec(2.0)), 1e-9));
  }
  {
    Fixture f(o);  // no source: the nearest pose's value
    f.mapper->getSymbolAtTime(sec(1.0));
    const Key k = f.mapper->getSymbolAtTime(sec(3.0));
    EXPECT_TRUE(f.mapper->estimate(k)->pose3().isApprox(groundTruth3(sec(1.0)), 1e-12));
  }
}

TEST(MapperTest, SeveralSourcesEachContributeABetweenFactorPerInterval) {
  MapperOptions o;
  o.initial_pose3 = groundTruth3(sec(0.0));
  Fixture f(o);
  f.mapper->addPoseSource(std::make_shared<ExactOdometry>("wheel", 3));
  f.mapper->addPoseSource(std::make_shared<ExactOdometry>("visual", 3, 0.05));
  f.mapper->addPoseSource(std::make_shared<testing::SilentSource>());
  for (int i = 0; i < 6; ++i) f.mapper->getSymbolAtTime(sec(i));
  auto r = f.mapper->commit();
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->poses_committed, 6u);
  EXPECT_EQ(r->links_added, 10u);  // 5 intervals x 2 answering sources
  const HighLevelGraph& g = f.mapper->graph();
  EXPECT_EQ(g.edgesOfPlugin("wheel").size(), 5u);
  EXPECT_EQ(g.edgesOfPlugin("visual").size(), 5u);
  EXPECT_EQ(g.edgesOfPlugin("null_motion").size(), 0u);
  EXPECT_EQ(g.edgesOfPlugin("anchor").size(), 1u);
  EXPECT_EQ(f.fake->numFactors(), 11u);
  for (const GraphEdge* e : g.edgesOfPlugin("wheel")) {
    ASSERT_EQ(e->vertices.size(), 2u);
    EXPECT_FALSE(e->time.isInstant());
  }
  auto snap = f.mapper->latestSnapshot();
  ASSERT_TRUE(snap);
  EXPECT_TRUE(chainConnected(*snap->graph, snap->trajectory));
  // Exact, consistent sources: the estimate is the ground truth.
  for (const auto& [t, k] : snap->trajectory) {
    EXPECT_TRUE(snap->estimates.pose3(k).isApprox(groundTruth3(t), 1e-6)) << t.toString();
  }
  EXPECT_EQ(snap->stats.continuous_factors, 10u);
}

TEST(MapperTest, NoSourceNullMotionKeepsChainConnected) {
  MapperOptions o;
  o.dimension = 2;
  o.null_motion_sigma_translation = 5.0;
  o.null_motion_sigma_rotation = 2.0;
  Fixture f(o);
  f.mapper->addPoseSource(std::make_shared<testing::SilentSource>());  // "never" from all
  for (int i = 0; i < 5; ++i) f.mapper->getSymbolAtTime(sec(i));
  // One absolute measurement at the last pose pulls the chain.
  const Key last = *f.mapper->findSymbolAtTime(sec(4));
  ASSERT_TRUE(
      f.mapper
          ->addFactor(std::make_shared<PositionFactor2>(last, Eigen::Vector2d(4, 0),
                                                        Eigen::Vector2d::Zero(), iso(2, 0.1)),
                      meta("gps"))
          .ok());
  auto r = f.mapper->finish();
  ASSERT_TRUE(r.ok()) << r.error();
  const HighLevelGraph& g = f.mapper->graph();
  const auto null_edges = g.edgesOfPlugin("null_motion");
  ASSERT_EQ(null_edges.size(), 4u);
  EXPECT_EQ(null_edges.front()->factor_type, "BetweenPose2");
  // The configured sigmas reach the factor.
  EXPECT_NEAR(null_edges.front()->covariance(0, 0), 25.0, 1e-9);
  EXPECT_NEAR(null_edges.front()->covariance(2, 2), 4.0, 1e-9);
  auto snap = f.mapper->latestSnapshot();
  EXPECT_TRUE(snap->final);
  EXPECT_TRUE(chainConnected(*snap->graph, snap->trajectory));
  EXPECT_EQ(snap->stats.null_motion_factors, 4u);
  // Equal null-motion weights spread the 4 m evenly: x_i = i (anchor at 0).
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(snap->poseAt(sec(i))->pose2().x(), i, 1e-3) << i;
  }
}

TEST(MapperTest, QueueingWindowHoldsRecentPosesAndFactors) {
  MapperOptions o;
  o.commit_delay_s = 1.0;
  Fixture f(o);
  auto odom = std::make_shared<ExactOdometry>("odom", 3);
  f.mapper->addPoseSource(odom);
  for (double t : {0.0, 0.5, 1.0, 1.5}) f.mapper->getSymbolAtTime(sec(t));
  const Key k15 = *f.mapper->findSymbolAtTime(sec(1.5));
  const Key k05 = *f.mapper->findSymbolAtTime(sec(0.5));
  ASSERT_TRUE(
      f.mapper
          ->addFactor(std::make_shared<PriorFactor>(k15, Variable::fromPose3(Pose3()), iso(6, 1.0)),
                      meta("p"))
          .ok());
  ASSERT_TRUE(
      f.mapper
          ->addFactor(std::make_shared<PriorFactor>(k05, Variable::fromPose3(Pose3()), iso(6, 1.0)),
                      meta("p"))
          .ok());
  auto r = f.mapper->commit();  // latest 1.5 -> cutoff 0.5
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->poses_committed, 2u);
  EXPECT_EQ(r->pending_poses, 2u);
  EXPECT_EQ(r->factors_committed, 1u);
  EXPECT_EQ(r->pending_factors, 1u);
  EXPECT_TRUE(r->optimised);
  EXPECT_FALSE(f.fake->hasVariable(k15));
  EXPECT_EQ(f.mapper->graph().edgesOfPlugin("odom").size(), 1u);  // only (0, 0.5) so far

  r = f.mapper->commit();  // nothing new has left the window
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->poses_committed, 0u);
  EXPECT_FALSE(r->optimised);

  f.mapper->notifyTime(sec(2.5));  // time moves on without a new pose
  r = f.mapper->commit();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->poses_committed, 2u);
  EXPECT_EQ(r->factors_committed, 1u);
  EXPECT_EQ(r->pending_factors, 0u);
  EXPECT_EQ(f.mapper->graph().edgesOfPlugin("odom").size(), 3u);
  EXPECT_EQ(f.mapper->statistics().splices, 0u);
}

TEST(MapperTest, WaitsForSourceThenGivesUpAfterPatience) {
  MapperOptions o;
  o.max_source_wait_s = 2.0;
  Fixture f(o);
  auto odom = std::make_shared<ExactOdometry>("odom", 3);
  odom->setHorizon(sec(1.0));
  f.mapper->addPoseSource(odom);
  for (double t : {0.0, 1.0, 2.0}) f.mapper->getSymbolAtTime(sec(t));
  auto r = f.mapper->commit();
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->waiting_for_source);
  EXPECT_EQ(r->poses_committed, 2u);
  EXPECT_EQ(r->pending_poses, 1u);

  odom->setHorizon(sec(2.0));  // the data arrives
  r = f.mapper->commit();
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->waiting_for_source);
  EXPECT_EQ(r->poses_committed, 1u);
  EXPECT_EQ(f.mapper->graph().edgesOfPlugin("odom").size(), 2u);

  // Stuck source: after commit_delay + max_source_wait the interval is
  // joined by null motion instead of blocking the map.
  f.mapper->getSymbolAtTime(sec(3.0));
  r = f.mapper->commit();
  EXPECT_TRUE(r->waiting_for_source);
  f.mapper->notifyTime(sec(5.5));
  r = f.mapper->commit();
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->waiting_for_source);
  EXPECT_EQ(r->poses_committed, 1u);
  EXPECT_EQ(f.mapper->graph().edgesOfPlugin("null_motion").size(), 1u);
  EXPECT_EQ(f.mapper->statistics().source_timeouts, 1u);
}

TEST(MapperTest, FinishTreatsNotYetAvailableAsNever) {
  Fixture f;
  auto odom = std::make_shared<ExactOdometry>("odom", 3);
  odom->setHorizon(sec(0.5));
  f.mapper->addPoseSource(odom);
  f.mapper->getSymbolAtTime(sec(0.0));
  f.mapper->getSymbolAtTime(sec(1.0));
  auto r = f.mapper->finish();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->poses_committed, 2u);
  EXPECT_EQ(f.mapper->graph().edgesOfPlugin("null_motion").size(), 1u);
  EXPECT_FALSE(f.mapper->finish().ok());  // twice is an error
}

TEST(MapperTest, AddFactorValidatesKeysTypesAndState) {
  Fixture f;
  Mapper& m = *f.mapper;
  const Key x = m.getSymbolAtTime(sec(0));
  EXPECT_FALSE(m.addFactor(nullptr, meta("p")).ok());
  // Unknown key.
  Status s = m.addFactor(
      std::make_shared<PriorFactor>(X(7), Variable::fromPose3(Pose3()), iso(6, 1)), meta("icp"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("x7"), std::string::npos);
  EXPECT_NE(s.message().find("icp"), std::string::npos);
  // Pose2 factor in a 3D mapper.
  s = m.addFactor(std::make_shared<PriorFactor>(x, Variable::fromPose2(Pose2()), iso(3, 1)),
                  meta("p"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Pose3"), std::string::npos);
  // Declared landmark: accepted.
  auto l = m.allocateKey('l');
  ASSERT_TRUE(l.ok());
  ASSERT_TRUE(m.addVariable(*l, Variable::fromPoint3(Eigen::Vector3d(1, 2, 3))).ok());
  EXPECT_FALSE(m.addVariable(*l, Variable::fromPoint3(Eigen::Vector3d::Zero())).ok());  // twice
  EXPECT_FALSE(m.addVariable(X(3), Variable::fromPose3(Pose3())).ok());
  EXPECT_FALSE(m.allocateKey('x').ok());
  FactorMetadata md = meta("landmarks");
  md.source_elements = {42};
  EXPECT_TRUE(m.addFactor(std::make_shared<PriorFactor>(
                              *l, Variable::fromPoint3(Eigen::Vector3d(1, 2, 3)), iso(3, 1)),
                          md)
                  .ok());
  EXPECT_TRUE(m.hasFactorsFor(42));
  EXPECT_FALSE(m.hasFactorsFor(43));
  ASSERT_TRUE(m.finish().ok());
  EXPECT_TRUE(f.fake->hasVariable(*l));
  EXPECT_FALSE(
      m.addFactor(std::make_shared<PriorFactor>(x, Variable::fromPose3(Pose3()), iso(6, 1)),
                  meta("p"))
          .ok());
}

TEST(MapperTest, AllocateKeySkipsDeclaredKeys) {
  Fixture f;
  ASSERT_TRUE(f.mapper->addVariable(L(0), Variable::fromPoint3(Eigen::Vector3d::Zero())).ok());
  ASSERT_TRUE(f.mapper->addVariable(L(1), Variable::fromPoint3(Eigen::Vector3d::Zero())).ok());
  EXPECT_EQ(*f.mapper->allocateKey('l'), L(2));
  EXPECT_EQ(*f.mapper->allocateKey('l'), L(3));
  EXPECT_EQ(*f.mapper->allocateKey('v'), V(0));
}

TEST(MapperTest, VariablesOfOneTimeInstanceShareACluster) {
  Fixture f;
  f.mapper->addPoseSource(std::make_shared<ExactOdometry>("odom", 3));
  const Key x0 = f.mapper->getSymbolAtTime(sec(0));
  const Key x1 = f.mapper->getSymbolAtTime(sec(1));
  ASSERT_TRUE(
      f.mapper->addVariable(V(0), Variable::fromVector(Eigen::Vector3d::Zero()), sec(1)).ok());
  ASSERT_TRUE(
      f.mapper->addVariable(B(0), Variable::fromVector(Eigen::VectorXd::Zero(6)), sec(1)).ok());
  ASSERT_TRUE(f.mapper
                  ->addFactor(std::make_shared<PriorFactor>(
                                  V(0), Variable::fromVector(Eigen::Vector3d::Ones()), iso(3, 1)),
                              meta("imu"))
                  .ok());
  ASSERT_TRUE(f.mapper
                  ->addFactor(std::make_shared<PriorFactor>(
                                  B(0), Variable::fromVector(Eigen::VectorXd::Zero(6)), iso(6, 1)),
                              meta("imu"))
                  .ok());
  ASSERT_TRUE(f.mapper->finish().ok());
  const VertexCluster* c = f.mapper->graph().clusterAt(sec(1));
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->keys, (std::vector<Key>{x1, V(0), B(0)}));
  EXPECT_EQ(f.mapper->graph().clusterAt(sec(0))->keys, std::vector<Key>{x0});
  EXPECT_EQ(f.mapper->graph().verticesOfKind(VariableKind::kVector).size(), 2u);
  EXPECT_EQ(f.mapper->graph().edgesOfPlugin("imu").size(), 2u);
  EXPECT_NEAR(f.mapper->estimate(V(0))->value()[0], 1.0, 1e-9);
}

TEST(MapperTest, OutputsGetSnapshotsAfterEachOptimisationAndOnceAtFinish) {
  Fixture f;
  auto out = std::make_shared<RecordingOutput>(/*covariances=*/true);
  f.mapper->addOutput(out);
  f.mapper->addPoseSource(std::make_shared<ExactOdometry>("odom", 3));
  f.mapper->getSymbolAtTime(sec(0));
  ASSERT_TRUE(f.mapper->commit().ok());
  f.mapper->getSymbolAtTime(sec(1));
  ASSERT_TRUE(f.mapper->commit().ok());
  ASSERT_TRUE(f.mapper->commit().ok());  // nothing new: no optimisation, no callback
  EXPECT_EQ(out->updates, 2);
  EXPECT_EQ(out->finishes, 0);
  ASSERT_TRUE(f.mapper->finish().ok());
  EXPECT_EQ(out->finishes, 1);
  ASSERT_TRUE(out->last);
  EXPECT_TRUE(out->last->final);
  EXPECT_EQ(out->last->sequence, 3u);
  EXPECT_EQ(out->last->trajectory.size(), 2u);
  EXPECT_EQ(out->last->covariances.size(), 2u);  // asked for
  EXPECT_EQ(out->last->covariances.begin()->second.rows(), 6);
  EXPECT_EQ(out->last->graph->numEdges(), 2u);  // anchor + odom
  EXPECT_EQ(out->last->stats.committed_poses, 2u);
  EXPECT_EQ(f.mapper->latestSnapshot().get(), f.mapper->latestSnapshot().get());
}

struct Blob : RawData {
  explicit Blob(int v) : value(v) {}
  int value;
  std::size_t byteSize() const override { return sizeof(*this); }
};

TEST(MapperTest, AttachedSensorDataReachesSnapshotsWithItsPose) {
  Fixture f;
  f.mapper->addPoseSource(std::make_shared<ExactOdometry>("odom", 3));
  const Key x0 = f.mapper->getSymbolAtTime(sec(0));
  ASSERT_TRUE(f.mapper->attachSensorData(x0, "laser", std::make_shared<Blob>(7)).ok());
  EXPECT_FALSE(f.mapper->attachSensorData(Key('x', 99), "laser", std::make_shared<Blob>(1)).ok());
  EXPECT_FALSE(f.mapper->attachSensorData(x0, "laser", nullptr).ok());
  ASSERT_TRUE(f.mapper->commit().ok());
  auto first = f.mapper->latestSnapshot();
  ASSERT_EQ(first->attached->size(), 1u);
  EXPECT_EQ((*first->attached)[0].pose, x0);
  EXPECT_EQ((*first->attached)[0].stamp, sec(0));
  EXPECT_EQ((*first->attached)[0].sensor, "laser");
  EXPECT_EQ(std::dynamic_pointer_cast<const Blob>((*first->attached)[0].data)->value, 7);

  // Nothing new attached: the next snapshot shares the list; then it grows.
  f.mapper->getSymbolAtTime(sec(1));
  ASSERT_TRUE(f.mapper->commit().ok());
  EXPECT_EQ(f.mapper->latestSnapshot()->attached.get(), first->attached.get());
  const Key x2 = f.mapper->getSymbolAtTime(sec(2));
  ASSERT_TRUE(f.mapper->attachSensorData(x2, "laser", std::make_shared<Blob>(9)).ok());
  ASSERT_TRUE(f.mapper->finish().ok());
  auto last = f.mapper->latestSnapshot();
  ASSERT_EQ(last->attached->size(), 2u);
  EXPECT_EQ((*last->attached)[1].stamp, sec(2));
  EXPECT_EQ(first->attached->size(), 1u);  // an old snapshot never changes
}

class FailingOutput : public OutputPlugin {
 public:
  std::string name() const override { return "failing"; }
  Status onUpdate(const MapSnapshot&) override { return Status::Error("disk full"); }
  Status onFinish(const MapSnapshot&) override { return Status::Error("disk full"); }
};

TEST(MapperTest, OutputErrorsAreCountedAndCommitAfterFinishFails) {
  Fixture f;
  f.mapper->addOutput(std::make_shared<FailingOutput>());
  f.mapper->getSymbolAtTime(sec(0));
  ASSERT_TRUE(f.mapper->commit().ok());  // the mapper continues despite the output
  ASSERT_TRUE(f.mapper->finish().ok());
  EXPECT_EQ(f.mapper->statistics().output_errors, 2u);
  EXPECT_FALSE(f.mapper->commit().ok());
}

}  // namespace
}  // namespace omnimapper::core
