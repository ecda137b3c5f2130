// Multi-threaded addFactor stress: 8 plugin threads create poses (partly at
// shared stamps, partly out of order) and add factors while a commit thread
// commits concurrently. Nothing may be lost or duplicated. Run it in the
// OMNIMAPPER_TSAN build to check the locking (see mapper.h).
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "fake_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "omnimapper/core/mapper/mapper.h"
#include "test_sources.h"

namespace omnimapper::core {
namespace {

constexpr int kThreads = 8;
constexpr int kPerThread = 300;

// Worker w: kPerThread poses at its own stamps (threads interleave, so creation
// is out of time order and late poses get spliced) and at stamps shared by all
// workers, a prior and a between factor for each, and some reads.
void runWorker(Mapper& mapper, int w, const NoiseModel& noise, std::atomic<int>& add_errors) {
  for (int i = 0; i < kPerThread; ++i) {
    const Timestamp own(static_cast<std::int64_t>(i) * 1'000'000 + w * 1000 + 1);
    const Timestamp shared(static_cast<std::int64_t>(i) * 1'000'000);
    const Key a = mapper.getSymbolAtTime(own);
    const Key b = mapper.getSymbolAtTime(shared);
    FactorMetadata meta;
    meta.plugin = "worker" + std::to_string(w);
    meta.source_elements = {static_cast<ElementId>(w * kPerThread + i)};
    if (!mapper
             .addFactor(std::make_shared<PriorFactor>(a, Variable::fromPose3(Pose3()), noise), meta)
             .ok()) {
      add_errors.fetch_add(1);
    }
    if (!mapper.addFactor(std::make_shared<BetweenPose3Factor>(b, a, Pose3(), noise), meta).ok()) {
      add_errors.fetch_add(1);
    }
    // Readers too.
    (void)mapper.estimate(a);
    (void)mapper.statistics();
  }
}

// After all workers and the final commit: every pose and factor once, in the
// Mapper, its graph and the backend.
void expectNothingLostOrDuplicated(Mapper& mapper, const testing::FakeBackend& fake) {
  const std::size_t plugin_factors = 2u * kThreads * kPerThread;
  const std::size_t poses = static_cast<std::size_t>(kThreads + 1) * kPerThread;
  const MapperStatistics stats = mapper.statistics();
  EXPECT_EQ(stats.poses, poses);  // one pose per stamp despite the races
  EXPECT_EQ(stats.committed_poses, poses);
  EXPECT_EQ(stats.factors_added, plugin_factors);
  EXPECT_EQ(stats.factors_committed, plugin_factors);
  EXPECT_EQ(stats.factors_pending, 0u);
  EXPECT_EQ(stats.factors_rejected, 0u);
  // Backend: plugin factors + one link per consecutive pair + the anchor.
  EXPECT_EQ(fake.numFactors(), plugin_factors + (poses - 1) + 1);
  EXPECT_EQ(fake.factorsAdded() - fake.factorsRemoved(), fake.numFactors());
  EXPECT_EQ(fake.factorsRemoved(), stats.splices);  // one odometry factor per split interval
  EXPECT_EQ(mapper.graph().numEdges(), fake.numFactors());
  EXPECT_EQ(fake.numVariables(), poses);
  for (int w = 0; w < kThreads; ++w) {
    EXPECT_EQ(mapper.graph().edgesOfPlugin("worker" + std::to_string(w)).size(), 2u * kPerThread);
  }
  // The chain is one link per consecutive pair, in time order.
  const auto odom = mapper.graph().edgesOfPlugin("odom");
  EXPECT_EQ(odom.size(), poses - 1);
  for (int i = 0; i < kThreads * kPerThread; ++i) EXPECT_TRUE(mapper.hasFactorsFor(i));
}

TEST(MapperStressTest, EightThreadsLoseNoFactor) {
  MapperOptions options;
  options.commit_delay_s = 0.002;  // a short window: many commits see partial data
  auto backend = std::make_unique<testing::FakeBackend>(/*solve=*/false);
  const testing::FakeBackend* fake = backend.get();
  auto created = Mapper::create(options, std::move(backend));
  ASSERT_TRUE(created.ok());
  Mapper& mapper = **created;
  mapper.addPoseSource(std::make_shared<testing::ExactOdometry>("odom", 3));
  auto output = std::make_shared<testing::RecordingOutput>();
  mapper.addOutput(output);
  const NoiseModel noise = *NoiseModel::isotropic(6, 1.0);

  std::atomic<bool> stop{false};
  std::atomic<int> commit_errors{0};
  std::thread committer([&] {
    while (!stop.load()) {
      if (!mapper.commit().ok()) commit_errors.fetch_add(1);
    }
  });
  std::atomic<int> add_errors{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < kThreads; ++w) {
    workers.emplace_back([&, w] { runWorker(mapper, w, noise, add_errors); });
  }
  for (auto& t : workers) t.join();
  stop.store(true);
  committer.join();
  auto fin = mapper.finish();
  ASSERT_TRUE(fin.ok()) << fin.error();

  EXPECT_EQ(add_errors.load(), 0);
  EXPECT_EQ(commit_errors.load(), 0);
  expectNothingLostOrDuplicated(mapper, *fake);
  EXPECT_EQ(output->finishes, 1);
}

}  // namespace
}  // namespace omnimapper::core
