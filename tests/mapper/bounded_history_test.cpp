// Bounded history (MapperOptions::history, issue 15): a fixed-lag Mapper
// retires what the backend marginalised, keeps the final estimates in
// MapSnapshot::frozen and gives the same trajectory as full history.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fixed_lag_drive.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/mapper/frozen_poses.h"

namespace omnimapper::core {
namespace {

using ::testing::HasSubstr;

TEST(BoundedHistory, SameTrajectoryAsFullHistoryWithTheLiveWindowOnly) {
  constexpr std::size_t kPoses = 700;
  constexpr int kLag = 30;
  auto bounded = testing::makeFixedLagMapper(kLag, /*retain=*/false, HistoryMode::kAuto);
  auto full = testing::makeFixedLagMapper(kLag, /*retain=*/true, HistoryMode::kFull);
  ASSERT_TRUE(bounded && full);
  std::mt19937_64 rng_a(3), rng_b(3);
  testing::drivePoses(*bounded, 0, kPoses, rng_a);
  testing::drivePoses(*full, 0, kPoses, rng_b);
  ASSERT_TRUE(bounded->finish().ok());
  ASSERT_TRUE(full->finish().ok());

  const auto b = bounded->latestSnapshot();
  const auto f = full->latestSnapshot();
  // The live window: about the lag, not the run.
  EXPECT_LE(b->trajectory.size(), static_cast<std::size_t>(kLag) + 2);
  EXPECT_LE(b->graph->numVertices(), static_cast<std::size_t>(kLag) + 2);
  EXPECT_EQ(b->numPoses(), kPoses);
  EXPECT_EQ(b->frozen->size() + b->trajectory.size(), kPoses);
  EXPECT_EQ(b->stats.retired_poses, b->frozen->size());
  EXPECT_EQ(f->frozen->size(), 0u);
  EXPECT_EQ(f->graph->numVertices(), kPoses);
  // Graph + retired = the whole run's factors.
  EXPECT_EQ(b->graph->numEdges() + b->stats.retired_factors, f->graph->numEdges());
  EXPECT_EQ(b->stats.retired_factors_by_plugin.at("gps") + b->graph->edgesOfPlugin("gps").size(),
            f->graph->edgesOfPlugin("gps").size());

  // Retiring only moves estimates out of the graph: same numbers.
  const Trajectory tb = trajectoryOf(*b), tf = trajectoryOf(*f);
  ASSERT_EQ(tb.size(), kPoses);
  ASSERT_EQ(tf.size(), kPoses);
  for (std::size_t i = 0; i < kPoses; ++i) {
    EXPECT_EQ(tb[i].stamp, tf[i].stamp);
    EXPECT_LT((tb[i].pose.translation() - tf[i].pose.translation()).norm(), 1e-12) << i;
  }
  // Lookups reach the frozen poses.
  const Key first = *full->findSymbolAtTime(testing::drivenStamp(0));
  ASSERT_TRUE(b->estimateOf(first).has_value());
  EXPECT_LT((b->estimateOf(first)->pose2().translation() - f->estimateOf(first)->pose2().translation())
                .norm(),
            1e-12);
  ASSERT_TRUE(b->poseAt(testing::drivenStamp(0)).has_value());
  ASSERT_TRUE(bounded->estimate(first).has_value());
}

TEST(BoundedHistory, LatePoseOlderThanTheRetiredPastIsDroppedAndCounted) {
  auto mapper = testing::makeFixedLagMapper(20, false, HistoryMode::kBounded);
  ASSERT_TRUE(mapper);
  std::mt19937_64 rng(5);
  testing::drivePoses(*mapper, 0, 200, rng);
  ASSERT_GT(mapper->statistics().retired_poses, 100u);
  // A measurement at 1.05 s, long retired: the pose is created (the API
  // cannot fail) but never committed, and its factor goes with it.
  const Key late = mapper->getSymbolAtTime(Timestamp::fromSeconds(1.05));
  FactorMetadata meta;
  meta.plugin = "gps";
  ASSERT_TRUE(mapper
                  ->addFactor(std::make_shared<PositionFactor2>(late, Eigen::Vector2d(1, 2),
                                                                Eigen::Vector2d::Zero(),
                                                                *NoiseModel::isotropic(2, 0.5)),
                              meta)
                  .ok());
  auto commit = mapper->commit();
  ASSERT_TRUE(commit.ok()) << commit.error();
  const MapperStatistics s = mapper->statistics();
  EXPECT_EQ(s.late_poses_dropped, 1u);
  EXPECT_EQ(s.late_factors_dropped, 1u);
  EXPECT_EQ(s.factors_pending, 0u);
  EXPECT_EQ(s.factors_rejected, 0u);
  EXPECT_FALSE(mapper->findSymbolAtTime(Timestamp::fromSeconds(1.05)).has_value());
}

TEST(BoundedHistory, FactorOnARetiredPoseIsRefusedWithAClearError) {
  auto mapper = testing::makeFixedLagMapper(20, false, HistoryMode::kAuto);
  ASSERT_TRUE(mapper);
  std::mt19937_64 rng(5);
  testing::drivePoses(*mapper, 0, 100, rng);
  const Key x0 = X(0), x99 = *mapper->findSymbolAtTime(testing::drivenStamp(99));
  auto f = std::make_shared<BetweenPose2Factor>(x0, x99, Pose2(), *NoiseModel::isotropic(3, 0.1));
  FactorMetadata meta;
  meta.plugin = "loops";
  const Status s = mapper->addFactor(f, meta);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("x0 has retired"));
  EXPECT_THAT(s.message(), HasSubstr("fixed lag"));
}

TEST(BoundedHistory, BoundedNeedsAFixedLagBackend) {
  BackendOptions b;
  b.mode = BackendMode::kBatch;
  MapperOptions o;
  o.history = HistoryMode::kBounded;
  auto created = Mapper::create(o, std::move(backend::createCeresBackend(b)).value());
  ASSERT_FALSE(created.ok());
  EXPECT_THAT(created.error(), HasSubstr("mapper.history: bounded needs backend.mode: fixed_lag"));
  EXPECT_TRUE(Mapper::boundedHistory(HistoryMode::kAuto, BackendMode::kFixedLag));
  EXPECT_FALSE(Mapper::boundedHistory(HistoryMode::kAuto, BackendMode::kSliding));
  EXPECT_FALSE(Mapper::boundedHistory(HistoryMode::kFull, BackendMode::kFixedLag));
}

TEST(FrozenPosesTest, ChunksLookupsAndTimeOrderAcrossALateSplice) {
  FrozenPosesBuilder builder;
  const std::size_t n = 2 * FrozenPoses::kChunkSize + 17;
  for (std::size_t i = 0; i < n; ++i) {
    // Pose 300 retires late (it was spliced in): its stamp lies in chunk 0.
    const double t = i == 300 ? 5.55 : 0.1 * static_cast<double>(i);
    builder.add(FrozenPose(Timestamp::fromSeconds(t), X(i),
                           Variable::fromPose2(Pose2(static_cast<double>(i), 0, 0))));
  }
  const auto view = builder.publish();
  EXPECT_EQ(builder.publish(), view);  // nothing new: the same view
  ASSERT_EQ(view->size(), n);
  EXPECT_EQ(view->chunks().size(), 3u);
  for (std::size_t i : {std::size_t{0}, std::size_t{255}, std::size_t{256}, std::size_t{300}, n - 1}) {
    const FrozenPose* p = view->find(X(i));
    ASSERT_NE(p, nullptr) << i;
    EXPECT_DOUBLE_EQ(p->estimate().pose2().x(), static_cast<double>(i));
  }
  EXPECT_EQ(view->find(X(n)), nullptr);
  ASSERT_NE(view->at(Timestamp::fromSeconds(5.55)), nullptr);
  EXPECT_EQ(view->at(Timestamp::fromSeconds(5.55))->key, X(300));
  EXPECT_EQ(view->at(Timestamp::fromSeconds(5.56)), nullptr);
  const auto ordered = view->inTimeOrder();
  ASSERT_EQ(ordered.size(), n);
  for (std::size_t i = 1; i < n; ++i) EXPECT_LE(ordered[i - 1]->time, ordered[i]->time);
  // An earlier view is not changed by later additions.
  builder.add(FrozenPose(Timestamp::fromSeconds(1e3), X(n), Variable::fromPose2(Pose2())));
  EXPECT_EQ(view->size(), n);
  EXPECT_EQ(builder.publish()->size(), n + 1);
}

}  // namespace
}  // namespace omnimapper::core
